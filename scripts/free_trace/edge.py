import sys, numpy as np
from an import *
p = sys.argv[1]
S, Y, selfex, ev, en, P = load(p)
d = selfex/3
def yarn_samples(y): return np.arange(Y[y][5], Y[y][5]+Y[y][6])
courses = [y for y in range(len(Y)) if not Y[y][1]]
m = len(courses)
bind = [y for y in range(len(Y)) if Y[y][1] and Y[y][2] < 0 and Y[y][0] == m-1 and not Y[y][3]][0]
cast = [y for y in range(len(Y)) if Y[y][1] and Y[y][2] < 0 and Y[y][0] == 0 and not Y[y][3]][0]
def openlk(thread, closed):
    t = thread
    ext = np.vstack([t[0] + 1e3*(t[0]-t[1])/np.linalg.norm(t[0]-t[1]), t, t[-1] + 1e3*(t[-1]-t[-2])/np.linalg.norm(t[-1]-t[-2])])
    a = 0.5*(ext[1:]+ext[:-1]); da = ext[1:]-ext[:-1]
    q1 = np.roll(closed, -1, 0); b = 0.5*(closed+q1); db = q1-closed
    r = a[:,None,:]-b[None,:,:]
    return (np.einsum('ijk,ijk->ij', r, np.cross(da[:,None,:], db[None,:,:]))/np.linalg.norm(r,axis=2)**3).sum()/(4*np.pi)
def edge_links(k):
    top = P[k][yarn_samples(courses[-1])].astype(float); bot = P[k][yarn_samples(courses[0])].astype(float)
    nb = len(top); n = Y[courses[0]][7]; per = nb//n
    B = P[k][yarn_samples(bind)].astype(float); C = P[k][yarn_samples(cast)].astype(float)
    heads, sinks = [], []
    for j in range(n):
        seg = top[j*per:(j+1)*per]; cut = seg[:,1].max() - 3*d
        heads.append(openlk(B, seg[seg[:,1] >= cut]))
        if j:
            seg = bot[j*per-per//2:j*per+per//2]; cut = seg[:,1].min() + 3*d
            sinks.append(openlk(C, seg[seg[:,1] <= cut]))
    return heads, sinks
step = int(sys.argv[2]) if len(sys.argv) > 2 else 50
for k in range(0, len(ev), step):
    h, s = edge_links(k)
    ys = [P[k][yarn_samples(c)][:,1].mean() for c in courses]
    zs = [np.ptp(P[k][yarn_samples(c)][:,2]) for c in courses]
    print(f"frame {k} eval {ev[k]} heads {' '.join(f'{v:+.2f}' for v in h)} sinkers {' '.join(f'{v:+.2f}' for v in s)} meanY {' '.join(f'{v:.3f}' for v in ys)} zrange {' '.join(f'{v:.3f}' for v in zs)}")
