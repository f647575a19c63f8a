import sys, math, json, numpy as np
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation
v=float(sys.argv[1]) if len(sys.argv)>1 else 1.0
T=float(sys.argv[2]) if len(sys.argv)>2 else 5
every=float(sys.argv[3]) if len(sys.argv)>3 else 0.1
sc=parse_scenario({"version":1,"walker":{"speed_mps":v},"max_time_s":T})
sim=Simulation(sc)
c=sim.controller
orig=c.update
last=[-1]
def upd(m,cmd,dt):
    q=orig(m,cmd,dt)
    if m.t-last[0]>=every-1e-9:
        last[0]=m.t
        R=m.pelvis_rot
        pitch=math.degrees(math.asin(-R[2][0])); roll=math.degrees(math.atan2(R[2][1],R[2][2]))
        fl=sim.data.xpos[sim.foot_ids['l']]; fr=sim.data.xpos[sim.foot_ids['r']]
        sw='l' if c.tel.stance=='r' else 'r'
        tg=c.feet[sw].target_xy
        print(f"t={m.t:5.2f} {c.tel.phase:6s} st={c.tel.stance} com=({m.com[0]:5.2f},{m.com[1]:5.2f},{m.com[2]:4.2f}) v=({m.com_vel[0]:5.2f},{m.com_vel[1]:5.2f}) sp={c.speed:4.2f} pit={pitch:5.1f} rol={roll:5.1f} L=({fl[0]:5.2f},{fl[1]:5.2f},{fl[2]:4.2f}) R=({fr[0]:5.2f},{fr[1]:5.2f},{fr[2]:4.2f}) tgt=({tg[0]:5.2f},{tg[1]:5.2f}) c={int(m.contact['l'])}{int(m.contact['r'])} kn={math.degrees(q['knee_l']):4.0f},{math.degrees(q['knee_r']):4.0f}")
    return q
c.update=upd
res=sim.run()
print(res.summary['status'], res.summary['message'])
