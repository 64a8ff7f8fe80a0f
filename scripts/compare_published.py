#!/usr/bin/env python3
"""Our answers on the shared real sets against their published ones, in sigmas.

Usage: scripts/compare_published.py DIR, where DIR holds the result files
tabb.yaml, vispih.yaml, visp2h.yaml and charuco.yaml written by
activecal_calibrate (docs/uncertainty.md gives the commands). The published
numbers are those of each set's SOURCE.md. Per pose: the rotation angle
between ours and theirs against our sigma about that rotation's axis (the
per-axis sigmas, correlations left out), and each translation axis's
difference against our sigma (and the jackknife's).
"""
import sys
import numpy as np
import yaml

DIR = sys.argv[1] if len(sys.argv) > 1 else "/tmp/real"
def rodr(v):
    v=np.array(v,float); th=np.linalg.norm(v)
    if th<1e-15: return np.eye(3)
    k=v/th; K=np.array([[0,-k[2],k[1]],[k[2],0,-k[0]],[-k[1],k[0],0]])
    return np.eye(3)+np.sin(th)*K+(1-np.cos(th))*K@K
def quat(x,y,z,w):
    q=np.array([w,x,y,z]);q/=np.linalg.norm(q);w,x,y,z=q
    return np.array([[1-2*(y*y+z*z),2*(x*y-z*w),2*(x*z+y*w)],[2*(x*y+z*w),1-2*(x*x+z*z),2*(y*z-x*w)],[2*(x*z-y*w),2*(y*z+x*w),1-2*(x*x+y*y)]])
def log(R):
    c=np.clip((np.trace(R)-1)/2,-1,1); th=np.arccos(c)
    if th<1e-12: return np.zeros(3)
    w=np.array([R[2,1]-R[1,2],R[0,2]-R[2,0],R[1,0]-R[0,1]])/(2*np.sin(th))
    return w*th
def cmp(name,res,Rp,tp,key='hand_from_camera',station=None):
    d=yaml.safe_load(open(res))['refined']
    if station is None:
        R=np.array(d[key]['rotation']); t=np.array(d[key]['translation'])*1e3
        u=d['uncertainty'][key]
    else:
        R=np.array(d['stations'][station]['world_from_base']['rotation']); t=np.array(d['stations'][station]['world_from_base']['translation'])*1e3
        u=d['uncertainty']['stations'][station]
    sr=np.radians(u['rotation_sigma_deg']); st=np.array(u['translation_sigma_mm'])
    sj=np.array(u.get('translation_sigma_jackknife_mm',[np.nan]*3))
    dl=log(R@Rp.T); ang=np.linalg.norm(dl); a=dl/ang if ang>0 else np.array([1,0,0])
    sang=np.sqrt(np.sum(a**2*sr**2))
    print(f"{name}: angle diff {np.degrees(ang):.3f} deg, sigma along it {np.degrees(sang):.3f} deg -> {ang/sang:.2f} sigma; t ours {np.round(t,1)} pub {np.round(tp,1)} |d|/sigma {np.round(np.abs(t-tp)/st,3)} (jackknife {np.round(np.abs(t-tp)/sj,2)})")
# Tabb: Z = gripper->camera = camera_from_gripper ; hand_from_camera = Z^-1
Z=np.array([[0.997365,-0.0725279,0.00171889,8.98549],[0.072544,0.997283,-0.0128158,29.718],[-0.000784715,0.0129068,0.999916,-2.96242]])
Rz=Z[:,:3]; tz=Z[:,3]
cmp('Tabb Z (hand_from_camera)',DIR + '/tabb.yaml',Rz.T,-Rz.T@tz)
X=np.array([[0.00471733,0.00619057,0.99997,-382.141],[-0.038563,0.999238,-0.00600412,44.7342],[-0.999245,-0.0385335,0.00495246,-2201.57]])
cmp('Tabb X (world_from_base)',DIR + '/tabb.yaml',X[:,:3],X[:,3],station=0)
cmp('ViSP eMc',DIR + '/vispih.yaml',rodr([0.001783530191,0.009173747947,1.581782359]),np.array([0.05771519632,-0.03392488515,-0.04227690244])*1e3)
cmp('ViSP rMc',DIR + '/visp2h.yaml',rodr([-1.104108108,-1.112745553,1.289540899]),np.array([0.9540358034,-0.05123574465,0.4762201018])*1e3)
# ChArUco q=(qx,qy,qz,qw)? given q=(-0.04535, -0.55788, 0.82826, -0.02665)
cmp('ChArUco T_base_camera (BA)',DIR + '/charuco.yaml',quat(-0.04535,-0.55788,0.82826,-0.02665),np.array([-0.01969,1.26198,0.28912])*1e3)

# The closed form's hand-eye against the refined one (docs/minima.md, the real sets), beside the refined hand-eye's own sigma: the closed form cannot be
# expected closer to the refined answer than the data determine that answer.
print()
for name, f in [('Tabb', 'tabb'), ('ViSP eye-in-hand', 'vispih'), ('ViSP eye-to-hand', 'visp2h'),
                ('ChArUco eye-to-hand', 'charuco')]:
    r = yaml.safe_load(open(DIR + '/' + f + '.yaml'))
    c, g = r['closed_form']['hand_from_camera'], r['refined']['hand_from_camera']
    dt = (np.array(c['translation']) - np.array(g['translation'])) * 1e3
    ang = np.degrees(np.linalg.norm(log(np.array(c['rotation']) @ np.array(g['rotation']).T)))
    u = r['refined']['uncertainty']['hand_from_camera']
    print(f"{name}: closed form - refined hand-eye {np.round(dt, 1)} mm (|d| {np.linalg.norm(dt):.1f} mm), "
          f"{ang:.2f} deg; refined sigma {np.round(u['translation_sigma_mm'], 1)} mm, "
          f"{np.round(u['rotation_sigma_deg'], 2)} deg")
