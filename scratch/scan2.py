import sys
import walker_addon.core.character as CH
for a in sys.argv[4:]:
    k,x=a.split('=')
    if hasattr(CH,k): setattr(CH,k,float(x))
sys.argv=[sys.argv[0]]+sys.argv[1:4]+[a for a in sys.argv[4:] if not hasattr(CH,a.split('=')[0])]
exec(open('scratch/scan.py').read())
