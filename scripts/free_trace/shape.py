import sys, numpy as np
from an import *
p = sys.argv[1]
S, Y, selfex, ev, en, P = load(p)
d = selfex/3
courses = [y for y in range(len(Y)) if not Y[y][1]]
m = len(courses); n = Y[courses[0]][7]
def cellsamples(i, j):
    y = courses[i]; c0 = int(S[Y[y][5], 2])
    r = np.arange(Y[y][5], Y[y][5]+Y[y][6]); return r[S[r,2] == c0 + j]
def dev(A, B):  # RMS after best rigid motion (Kabsch), in units of d
    a = A - A.mean(0); b = B - B.mean(0)
    U, s, Vt = np.linalg.svd(a.T @ b); D = np.diag([1, 1, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    return np.sqrt(((a @ R - b)**2).sum(1).mean())/d
step = int(sys.argv[2])
ring = lambda i, j: min(i, j, m-1-i, n-1-j)
for k in list(range(0, len(ev), step)) + [len(ev)-1]:
    D = np.array([[dev(P[k][cellsamples(i,j)].astype(float), P[0][cellsamples(i,j)].astype(float)) for j in range(n)] for i in range(m)])
    byring = [D[np.array([[ring(i,j) == r for j in range(n)] for i in range(m)])].mean() for r in range((min(m,n)+1)//2)]
    ys = [P[k][np.arange(Y[y][5], Y[y][5]+Y[y][6])][:,1].mean() for y in courses]
    order = all(ys[i] < ys[i+1] for i in range(m-1))
    print(f"frame {k} eval {ev[k]}: loop shape change (RMS, d) by ring from edge: {' '.join(f'{v:.2f}' for v in byring)}  courses ordered in y: {order}")
