import sys, numpy as np
import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot as plt
from an import *
p = sys.argv[1]; frames = [int(v) for v in sys.argv[2].split(',')]
S, Y, selfex, ev, en, P = load(p)
fig, ax = plt.subplots(3, len(frames), figsize=(3.2*len(frames), 9))
cols = plt.cm.tab10.colors
for c, k in enumerate(frames):
    k = min(k, len(ev)-1)
    for y in range(len(Y)):
        idx = np.arange(Y[y][5], Y[y][5]+Y[y][6])
        Q = P[k][idx]
        col = cols[Y[y][0] % 10] if not Y[y][1] else 'k'
        lw = 1.0 if not Y[y][1] else 0.6
        for r, (a, b) in enumerate([(0,1),(0,2),(2,1)]):
            ax[r][c].plot(Q[:,a], Q[:,b], color=col, lw=lw)
    for r in range(3): ax[r][c].set_aspect('equal')
    ax[0][c].set_title(f'frame {k} eval {ev[k]}')
plt.tight_layout(); plt.savefig(f'{p}_{sys.argv[3] if len(sys.argv)>3 else "f"}.png', dpi=70)
