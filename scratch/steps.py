import sys, math
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation
v=float(sys.argv[1]) if len(sys.argv)>1 else 1.0
T=float(sys.argv[2]) if len(sys.argv)>2 else 8
h=float(sys.argv[3]) if len(sys.argv)>3 else 1.75
sc=parse_scenario({"version":1,"walker":{"speed_mps":v,"height_m":h,"mass_kg":70*(h/1.75)**2},"max_time_s":T})
import walker_addon.core.controller as CC
for a in sys.argv[4:]:
    k,x=a.split("="); setattr(CC,k,float(x))
sim=Simulation(sc); c=sim.controller; orig=c.update
st=[None,None]
def upd(m,cmd,dt):
    ph=(c.tel.phase,c.tel.stance)
    q=orig(m,cmd,dt)
    if (c.tel.phase,c.tel.stance)!=ph:
        sw=ph[1]=='r' and 'l' or 'r'
        f=c.feet[sw]
        w=c.omega
        R=m.pelvis_rot
        pitch=math.degrees(math.asin(-R[2][0])); roll=math.degrees(math.atan2(R[2][1],R[2][2])); yw=math.degrees(math.atan2(R[1][0],R[0][0]))
        print(f"t={m.t:5.2f} {ph[0]}->{c.tel.phase} st={c.tel.stance} com=({m.com[0]:5.2f},{m.com[1]:5.2f}) v=({m.com_vel[0]:5.2f},{m.com_vel[1]:5.2f}) xi=({m.com[0]+m.com_vel[0]/w:5.2f},{m.com[1]+m.com_vel[1]/w:5.2f}) "
              f"L=({m.ankle_pos['l'][0]:5.2f},{m.ankle_pos['l'][1]:5.2f}) R=({m.ankle_pos['r'][0]:5.2f},{m.ankle_pos['r'][1]:5.2f}) tgt{sw}=({f.target_xy[0]:5.2f},{f.target_xy[1]:5.2f}) pit={pitch:4.1f} rol={roll:4.1f} yaw={yw:5.1f} fy={math.degrees(c.feet['l'].planted_yaw):5.1f},{math.degrees(c.feet['r'].planted_yaw):5.1f} c={int(m.contact['l'])}{int(m.contact['r'])}")
    return q
c.update=upd
res=sim.run()
print(res.summary['status'], res.summary['message'], res.summary.get('mean_speed_mps'))
