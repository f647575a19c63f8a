import sys, time, json, numpy as np
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation
v=float(sys.argv[1]) if len(sys.argv)>1 else 1.0
T=float(sys.argv[2]) if len(sys.argv)>2 else 20
h=float(sys.argv[3]) if len(sys.argv)>3 else 1.75
sc=parse_scenario({"version":1,"walker":{"speed_mps":v,"height_m":h,"mass_kg":70*(h/1.75)**2},"max_time_s":T})
sim=Simulation(sc)
t=time.perf_counter(); res=sim.run(); el=time.perf_counter()-t
s=res.summary
print(json.dumps({k:s[k] for k in ("status","message","mean_speed_mps","steps","real_time_factor")}), json.dumps({k:(round(v,3) if isinstance(v,float) else v) for k,v in s["gait"].items()}))
c=res.com
for i in range(0,len(c),30): 
    print(f"{res.frame_time[i]:5.1f} com {c[i,0]:6.2f} {c[i,1]:6.2f} {c[i,2]:5.2f}  feet {res.foot_contact[i].astype(int)} phase")
