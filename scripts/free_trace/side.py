import sys, numpy as np
from an import *
p = sys.argv[1]; cols = int(sys.argv[2])
S, Y, selfex, ev, en, P = load(p)
d = selfex/3
courses = [y for y in range(len(Y)) if not Y[y][1]]
n = Y[courses[0]][7]
pairs = []  # (leg idx array, head idx array, i, j)
P0 = P[0]
for i in range(len(courses)-1):
    lo, up = courses[i], courses[i+1]
    for j in range(n):
        ls = [s for s in range(Y[up][5], Y[up][5]+Y[up][6]) if int(S[s,2]) == Y[up][5]*0 + int(S[Y[up][5],2]) + j]
        ls = [s for s in ls if 0.1 < S[s,6]*cols - j < 0.9]
        hs = [s for s in range(Y[lo][5], Y[lo][5]+Y[lo][6]) if int(S[s,2]) == int(S[Y[lo][5],2]) + j]
        ys = P0[hs][:,1]; top = ys.max(); height = np.ptp(ys)
        hs = [s for s in hs if P0[s,1] >= top - 0.2126*height]
        pairs.append((np.array(ls), np.array(hs), i, j))
def wrong(k, sig=None):
    out = []
    for q, (ls, hs, i, j) in enumerate(pairs):
        A = P[k][ls].astype(float); B = P[k][hs].astype(float)
        D = A[:,None,:] - B[None,:,:]
        r2 = D[...,0]**2 + D[...,1]**2
        near = r2 < d*d
        dz = D[...,2][near]
        s = sig[q] if sig is not None else np.sign(dz.mean()) if len(dz) else 0
        out.append((s, (s*dz < 0).sum(), near.sum()))
    return out
sig = [s for s, _, _ in wrong(0)]
print('sigma per (i,j):', ''.join('+' if s > 0 else '-' if s < 0 else '0' for s in sig))
step = int(sys.argv[3])
for k in range(0, len(ev), step):
    w = wrong(k, sig)
    tot = sum(b for _, _, b in w); bad = sum(a for _, a, _ in w)
    per = ' '.join(f"{a}/{b}" for _, a, b in w)
    print(f"frame {k} eval {ev[k]}: wrong-side pairs {bad}/{tot}  per loop (i,j): {per}")
