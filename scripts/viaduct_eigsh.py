#!/usr/bin/env python3
"""The 100-span viaduct of examples/viaduct100.toml, solved with SciPy's shift-invert
Lanczos (ARPACK) as the reference for `vbi modes`.

The FE model is the same as vbi's (crates/vbi/src/bridge): Hermite cubic beam
elements with consistent mass, DOFs (w, θ) node by node, 20 equal elements per 30 m
span, EI = 9.6e9 N·m², m = 1.5e4 kg/m, the w DOF of every (rigid) support removed.
Element matrices: Przemieniecki, Theory of Matrix Structural Analysis (1968), §11.7.

    scripts/viaduct_eigsh.py [VBI_MODES_JSON]

prints ω1, ω50 and the time of `eigsh(K, k=50, M=M, sigma=0, which='LM')`; with the
output of `vbi modes examples/viaduct100.toml --json` (a file, or - for stdin) it also
prints the largest relative difference of the 50 angular frequencies.
"""

import json
import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

SPANS = 100
SPAN_LENGTH = 30.0  # m
ELEMENTS_PER_SPAN = 20
EI = 9.6e9  # N·m²
MASS = 1.5e4  # kg/m
MODES = 50


def element_matrices(h):
    """Uniform Hermite element stiffness and consistent mass, DOFs [w1, θ1, w2, θ2]."""
    k = EI / h**3 * np.array(
        [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
        ]
    )
    m = MASS * h / 420.0 * np.array(
        [
            [156.0, 22.0 * h, 54.0, -13.0 * h],
            [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
            [54.0, 13.0 * h, 156.0, -22.0 * h],
            [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
        ]
    )
    return k, m


def assemble():
    """Free-DOF sparse K and M (CSC), rigid supports removing w."""
    elements = SPANS * ELEMENTS_PER_SPAN
    nodes = elements + 1
    h = SPAN_LENGTH / ELEMENTS_PER_SPAN
    ke, me = element_matrices(h)
    rows, cols, kv, mv = [], [], [], []
    for e in range(elements):
        dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]
        for i in range(4):
            for j in range(4):
                rows.append(dofs[i])
                cols.append(dofs[j])
                kv.append(ke[i, j])
                mv.append(me[i, j])
    total = 2 * nodes
    k = sp.coo_matrix((kv, (rows, cols)), shape=(total, total)).tocsc()
    m = sp.coo_matrix((mv, (rows, cols)), shape=(total, total)).tocsc()
    supports = {2 * (s * ELEMENTS_PER_SPAN) for s in range(SPANS + 1)}
    free = np.array([d for d in range(total) if d not in supports])
    return k[free][:, free].tocsc(), m[free][:, free].tocsc()


def main():
    t0 = time.perf_counter()
    k, m = assemble()
    t1 = time.perf_counter()
    values, _ = sla.eigsh(k, k=MODES, M=m, sigma=0, which="LM")
    t2 = time.perf_counter()
    omega = np.sqrt(np.sort(values))
    print(f"free DOFs {k.shape[0]}, assembly {t1 - t0:.3f} s, eigsh {t2 - t1:.3f} s")
    print(f"omega_1  = {omega[0]:.12f} rad/s")
    print(f"omega_{MODES} = {omega[-1]:.12f} rad/s")
    if len(sys.argv) > 1:
        text = sys.stdin.read() if sys.argv[1] == "-" else open(sys.argv[1]).read()
        vbi = np.array(json.loads(text)["angular_frequency"])
        if len(vbi) != MODES:
            sys.exit(f"vbi gives {len(vbi)} modes, {MODES} expected")
        rel = np.abs(vbi - omega) / omega
        worst = int(np.argmax(rel))
        print(f"vbi vs eigsh: largest relative difference {rel[worst]:.3e} (mode {worst + 1})")


if __name__ == "__main__":
    main()
