import sys, math, time
import walker_addon.core.controller as C
import walker_addon.core.gait as G
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation
# usage: scan.py speed T height NAME=val ...
v=float(sys.argv[1]); T=float(sys.argv[2]); h=float(sys.argv[3])
for a in sys.argv[4:]:
    k,x=a.split('='); mod=G if hasattr(G,k) else C; setattr(mod,k,float(x))
sc=parse_scenario({"version":1,"walker":{"speed_mps":v,"height_m":h,"mass_kg":70*(h/1.75)**2},"max_time_s":T})
t0=time.time(); res=Simulation(sc).run()
s=res.summary
import numpy as np
q=res.body_xquat[:,1]  # torso
yaw=np.degrees(np.arctan2(2*(q[:,0]*q[:,3]+q[:,1]*q[:,2]),1-2*(q[:,2]**2+q[:,3]**2)))
i3=np.searchsorted(res.frame_time,3.0)
print(f"{' '.join(sys.argv[4:])} v={v} h={h}: {s['status']} {s['message']} mean_v={s['mean_speed_mps']} yawdev={np.abs(yaw[i3:]).max() if len(yaw)>i3 else -1:.1f} wall={time.time()-t0:.1f}s", {k:(round(x,2) if isinstance(x,float) else x) for k,x in s['gait'].items()} if '-g' in sys.argv[0] else '')
