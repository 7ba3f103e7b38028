#!/usr/bin/python3
# Decomposes test_mesh_truth's label errors by truth/ours bone pair, by region (inside a
# node sphere where bones meet / within 3 voxels of a far bone's primitive / elsewhere),
# by bone graph distance and by how much farther our bone's primitive is.
# Usage (Debian's numpy, /usr/bin/python3):
#   SKELSEG_SEED=3 SKELSEG_DUMP=/tmp/d_ build/test_mesh_truth --gtest_filter='*Quadruped*'
#   /usr/bin/python3 tools/label_errors/decompose.py /tmp/d_:quadruped [PREFIX:TOY ...]
# reads PREFIX<toy>.csv (the vertex dump) and PREFIX<toy>.truth.json.
import json
import sys
from collections import Counter

import numpy as np

VOX = 0.25/128
def load(prefix, toy):
    t = json.load(open(prefix + toy + '.truth.json'))
    d = np.loadtxt(prefix + toy + '.csv', delimiter=',')
    return t, d
def prim_sdf(p, X):
    a = np.array(p['a']); b = np.array(p['b']); ra = p['ra']; rb = p['rb']
    ba = b - a; L2 = ba @ ba
    if L2 < 1e-16:
        return np.linalg.norm(X - a, axis=1) - max(ra, rb)
    # round cone exact sdf (iq)
    l2 = L2; rr = ra - rb; a2 = l2 - rr*rr; il2 = 1.0/l2
    pa = X - a; y = pa @ ba; z = y - l2
    xv = pa*l2 - np.outer(y, ba); x2 = np.einsum('ij,ij->i', xv, xv)
    y2 = y*y*l2; z2 = z*z*l2
    k = np.sign(rr)*rr*rr*x2
    out = np.empty(len(X))
    m1 = np.sign(z)*a2*z2 > k
    m2 = (~m1) & (np.sign(y)*a2*y2 < k)
    m3 = ~(m1 | m2)
    out[m1] = np.sqrt(x2[m1] + z2[m1])*il2 - rb
    out[m2] = np.sqrt(x2[m2] + y2[m2])*il2 - ra
    out[m3] = (np.sqrt(x2[m3]*a2*il2) + y[m3]*rr)*il2 - ra
    return out
def analyse(prefix, toy, show=8):
    t, d = load(prefix, toy)
    W = np.array(t['world_to_model']).reshape(4, 4)
    Xw = d[:, 7:10]; X = Xw @ W[:3, :3].T + W[:3, 3]
    lab = d[:, 3].astype(int); prim_lab = d[:, 4].astype(int); mine = d[:, 5].astype(int)
    names = [b['name'] for b in t['bones']]
    nodes = {n['name']: i for i, n in enumerate(t['nodes'])}
    npos = np.array([n['position_model'] for n in t['nodes']]); nrad = np.array([n['radius'] for n in t['nodes']])
    bones = [(nodes[b['parent']], nodes[b['child']]) for b in t['bones']]
    nb = len(bones)
    G = np.full((nb, nb), 99); 
    for i in range(nb):
        G[i, i] = 0
        for j in range(nb):
            if i != j and set(bones[i]) & set(bones[j]): G[i, j] = 1
    for k in range(nb):
        G = np.minimum(G, G[:, [k]] + G[[k], :])
    deg = Counter(); 
    for a, b in bones: deg[a] += 1; deg[b] += 1
    # sdf per bone label (min over its primitives)
    S = np.full((len(X), nb), np.inf)
    for p in t['primitives']:
        S[:, p['bone']] = np.minimum(S[:, p['bone']], prim_sdf(p, X))
    n = len(X); wrong = mine != lab
    # regions
    in_shared = np.zeros(n, bool); which_node = np.full(n, -1)
    for i in range(len(npos)):
        if deg[i] >= 2:
            m = np.linalg.norm(X - npos[i], axis=1) < nrad[i]
            which_node[m & ~in_shared] = i; in_shared |= m
    far_sdf = np.full(n, np.inf)
    for b in range(nb):
        far = G[lab.clip(0), b] >= 3
        far_sdf = np.where(far, np.minimum(far_sdf, S[:, b]), far_sdf)
    near_contact = far_sdf < 3*VOX
    region = np.where(near_contact, 'contact', np.where(in_shared, 'shared_sphere', 'elsewhere'))
    # margin: how much nearer the truth primitive is than ours (voxels)
    margin = np.where(mine >= 0, (S[np.arange(n), mine.clip(0)] - S[np.arange(n), lab.clip(0)]) / VOX, np.inf)
    print(f'== {prefix}{toy}: {n} vertices, accuracy {100*(1-wrong.mean()):.2f}%  (label noise: nearest sample != nearest primitive at {100*(lab!=prim_lab).mean():.2f}%)')
    for r in ['shared_sphere', 'contact', 'elsewhere']:
        m = region == r
        print(f'  {r:14s}: {100*m.mean():5.1f}% of vertices, accuracy there {100*(1-wrong[m].mean()):5.1f}%, cost {100*(wrong & m).sum()/n:5.2f} points')
    gd = np.where(mine >= 0, G[lab.clip(0), mine.clip(0)], 99)
    for g in [1, 2]:
        print(f'  wrong with graph distance {g}: {100*(wrong & (gd==g)).sum()/n:.2f} points; >=3: {100*(wrong&(gd>=3)).sum()/n:.2f}')
    for lo, hi in [(0, 1), (1, 2), (2, 4), (4, 1e9)]:
        m = wrong & (margin >= lo) & (margin < hi)
        print(f'  wrong, our bone\'s primitive {lo}-{hi} voxels farther: {100*m.sum()/n:.2f} points')
    c = Counter()
    for i in np.nonzero(wrong)[0]:
        c[(names[lab[i]], names[mine[i]] if mine[i] >= 0 else 'none', region[i], t['nodes'][which_node[i]]['name'] if which_node[i] >= 0 else '-')] += 1
    print('  worst (truth as ours, region, node sphere): points, median margin')
    for k, v in c.most_common(show):
        idx = [i for i in np.nonzero(wrong)[0] if names[lab[i]] == k[0] and region[i] == k[2]]
        print(f'   {100*v/n:5.2f}  {k[0]} as {k[1]} [{k[2]} {k[3]}]')
    return dict(X=X, lab=lab, mine=mine, S=S, region=region, margin=margin, t=t, G=G, names=names, npos=npos, nrad=nrad)
if __name__ == '__main__':
    for a in sys.argv[1:]:
        pre, toy = a.rsplit(':', 1)
        analyse(pre, toy)
