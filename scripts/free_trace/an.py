import numpy as np, sys
from scipy.spatial import cKDTree
def load(prefix):
    L = open(prefix + '.hdr').read().split('\n')
    ns, ny = map(int, L[0].split())
    S = np.array([[float(v) for v in l.split()] for l in L[1:1+ns]])
    Y = np.array([[int(v) for v in l.split()] for l in L[1+ns:1+ns+ny]])
    selfex = float(L[1+ns+ny])
    raw = open(prefix + '.bin', 'rb').read()
    rec = 16 + 12*ns
    nf = len(raw)//rec
    ev = np.zeros(nf, int); en = np.zeros(nf); P = np.zeros((nf, ns, 3), np.float32)
    for k in range(nf):
        b = raw[k*rec:(k+1)*rec]
        ev[k] = np.frombuffer(b[:8], np.int64)[0]; en[k] = np.frombuffer(b[8:16])[0]
        P[k] = np.frombuffer(b[16:], np.float32).reshape(ns, 3)
    return S, Y, selfex, ev, en, P

def lk(A, B):
    # exact linking number of closed polygons A (n,3), B (m,3) (Klenin-Langowski solid angles)
    a0 = A; a1 = np.roll(A, -1, 0); b0 = B; b1 = np.roll(B, -1, 0)
    r1 = b0[None,:,:] - a0[:,None,:]; r2 = b1[None,:,:] - a0[:,None,:]
    r3 = b1[None,:,:] - a1[:,None,:]; r4 = b0[None,:,:] - a1[:,None,:]
    def nrm(u, v):
        c = np.cross(u, v); n = np.linalg.norm(c, axis=-1, keepdims=True); return c/np.maximum(n, 1e-300)
    n1 = nrm(r1, r2); n2 = nrm(r2, r3); n3 = nrm(r3, r4); n4 = nrm(r4, r1)
    cl = lambda x: np.arcsin(np.clip(x, -1, 1))
    om = cl((n1*n2).sum(-1)) + cl((n2*n3).sum(-1)) + cl((n3*n4).sum(-1)) + cl((n4*n1).sum(-1))
    sgn = np.sign((np.cross(r3 - r4, r2 - r1)*r1).sum(-1))  # ((a1-a0)x(b1-b0)).r1 : r3-r4 = b1-b0... careful
    # (a1 - a0) = r1 - r4 ; (b1 - b0) = r2 - r1
    sgn = np.sign((np.cross(r1 - r4, r2 - r1)*r1).sum(-1))
    return (om*sgn).sum()/(4*np.pi)

def curves(S, Y):
    """closed curves: each cell of each yarn (samples in order), closed by its chord"""
    cells = {}
    for i in range(len(S)):
        cells.setdefault(int(S[i,2]), []).append(i)
    cellYarn = {c: int(S[v[0],0]) for c, v in cells.items()}
    return cells, cellYarn

def describe(Y, c, cells, S):
    y = int(S[cells[c][0],0]); yy = Y[y]
    first_cell = min(cc for cc in cells if int(S[cells[cc][0],0]) == y)
    kind = 'course' if not yy[1] else ('closing' if yy[3] else ('turn' if yy[2] >= 0 else ('bindoff' if yy[0] > 0 else 'caston')))
    return f"{kind}{yy[0]}.{c-first_cell}"

def pairsinfo(S, Y, selfex, P, r):
    """pairs within r: (i,j,dist,excluded)"""
    t = cKDTree(P)
    pr = t.query_pairs(r, output_type='ndarray')
    i, j = pr[:,0], pr[:,1]
    dist = np.linalg.norm(P[i]-P[j], axis=1)
    same = (S[i,1] == S[j,1]) & (np.abs(S[i,3]-S[j,3]) < selfex)
    junc = (S[i,4] >= 0) & (S[i,4] == S[j,4]) & (S[i,5] + S[j,5] < 2*selfex)
    return i, j, dist, same | junc
