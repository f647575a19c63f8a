import sys, math
import walker_addon.core.controller as C
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation
sc=parse_scenario({"version":1,"walker":{"speed_mps":1.0},"max_time_s":3.0})
sim=Simulation(sc); c=sim.controller
orig_sw=c._swing_angles
log=[]
def sw(m,side,target,yaw,shift=(0,0)):
    if shift==(0,0): log.append((m.t,side,target,m.ankle_pos[side],m.pelvis_pos,c.feet[side].target_xy, m.contact[side]))
    return orig_sw(m,side,target,yaw,shift)
c._swing_angles=sw
sim.run()
for t,s,tg,a,p,ft,ct in log:
    if 1.6<t<2.3: print(f"{t:5.2f} {s} cmd=({tg[0]:5.2f},{tg[2]:5.3f}) act=({a[0]:5.2f},{a[2]:5.3f}) err={a[0]-tg[0]:6.3f} tgt={ft[0]:5.2f} pel={p[0]:5.2f} c={int(ct)}")
