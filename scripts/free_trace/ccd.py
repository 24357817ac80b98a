import sys, numpy as np
from scipy.spatial import cKDTree
from an import *
p = sys.argv[1]
S, Y, selfex, ev, en, P = load(p)
d = selfex/3
cells, cellYarn = curves(S, Y)
# segments: consecutive samples of one yarn
a = np.array([i for i in range(len(S)-1) if S[i,0] == S[i+1,0]])
b = a + 1
def name(i): return describe(Y, int(S[i,2]), cells, S)
def closest(P, i, j):
    p0, p1, q0, q1 = P[a[i]], P[b[i]], P[a[j]], P[b[j]]
    u = p1-p0; v = q1-q0; w = p0-q0
    A = (u*u).sum(1); B = (u*v).sum(1); C = (v*v).sum(1); D = (u*w).sum(1); E = (v*w).sum(1)
    den = A*C-B*B
    s = np.where(den > 1e-12, (B*E-C*D)/np.maximum(den,1e-12), 9)
    t = np.where(den > 1e-12, (A*E-B*D)/np.maximum(den,1e-12), 9)
    dv = (p0 + s[:,None]*u) - (q0 + t[:,None]*v)
    cr = np.cross(u, v); cn = np.linalg.norm(cr, axis=1)
    sin = cn/np.sqrt(A*C)
    tri = (cr*w).sum(1)/np.maximum(cn, 1e-300)
    ok = (sin > 0.3) & (s > -0.5) & (s < 1.5) & (t > -0.5) & (t < 1.5)
    return np.linalg.norm(dv, axis=1), np.where(ok, np.sign(tri), 0)
found = 0
for k in range(len(ev)-1):
    M = 0.5*(P[k][a]+P[k][b]).astype(float)
    pr = cKDTree(M).query_pairs(1.5*d, output_type='ndarray')
    i, j = pr[:,0], pr[:,1]
    si, sj = a[i], a[j]
    sameyarn = (S[si,0] == S[sj,0]) & (np.abs(si-sj) <= 4)
    nearchain = (S[si,1] == S[sj,1]) & (np.abs(S[si,3]-S[sj,3]) < 1.2*d)
    atjoint = (S[si,4] >= 0) & (S[si,4] == S[sj,4]) & (S[si,5] < 0.7*d) & (S[sj,5] < 0.7*d)
    keep = ~(sameyarn | nearchain | atjoint)
    i, j = i[keep], j[keep]
    d0, s0 = closest(P[k].astype(float), i, j)
    d1, s1 = closest(P[k+1].astype(float), i, j)
    flip = (s0*s1 < 0) & (d0 < 1.45*d) & (d1 < 1.45*d)
    if k == 0 and len(sys.argv) > 2: print("debug", (s0 != 0).sum(), (s0*s1 < 0).sum(), len(d0), np.sort(d0)[:5]/d)
    if flip.any():
        for q in np.nonzero(flip)[0][:3]:
            x, y = a[i[q]], a[j[q]]
            same = S[x,1] == S[y,1] and abs(S[x,3]-S[y,3]) < selfex
            junc = S[x,4] >= 0 and S[x,4] == S[y,4] and S[x,5]+S[y,5] < 2*selfex
            print(f"frame {k}->{k+1} eval {ev[k]}: {name(x)} ~ {name(y)} dist {d0[q]/d:.2f}d -> {d1[q]/d:.2f}d, excluded: {'self' if same else ''}{'junction' if junc else ''} arcsep {abs(S[x,3]-S[y,3])/d:.1f}d jarcs {S[x,5]/d:.1f},{S[y,5]/d:.1f}")
        found += flip.sum()
        if found > 40: break
print('done', len(ev), 'frames, flips', found)
