"""Each limiting group's attainability mesh holds only the vertices its faces use
(app/surfaces.py ``compact``), its triangles where they were."""
from __future__ import annotations

import numpy as np

from aeset.app import surfaces


def test_compact_keeps_the_triangles_and_drops_the_unused_vertices():
    rng = np.random.default_rng(0)
    verts = rng.random((50, 3)).astype(np.float32)
    faces = rng.choice([3, 7, 8, 20, 41, 44], size=(9, 3)).astype(np.uint32)
    cv, cf = surfaces.compact(verts, faces)
    assert len(cv) == len(np.unique(faces)) == 6 and cf.dtype == faces.dtype
    assert np.array_equal(cv[cf], verts[faces])  # every triangle's corners where they were


def test_a_stacks_attainability_groups_use_all_their_vertices_and_keep_the_simplified_triangles():
    """An f16-sl alpha x beta x omega_v stack: every vertex of a limiting group's mesh is a corner
    of one of its triangles; the groups' triangles together are the clustered surface's, corner
    for corner (``surfaces.cluster`` of the unsimplified surface, in scene coordinates)."""
    from aeset.app import scene
    from aeset.engine.compute import AxisSpec, SectionSpec, compute
    from aeset.engine.units import DEG

    sec = compute(SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                              (AxisSpec("alpha", -10 * DEG, 45 * DEG, 16), AxisSpec("beta", -20 * DEG, 20 * DEG, 16),
                               AxisSpec("omega_v", -150 * DEG, 150 * DEG, 4))))
    lay = scene.layout_for(sec)
    meshes = [m for m in scene.surface_meshes(sec, lay) if m[0] == "attainability"]
    assert len(meshes) >= 2
    for _, g, v, f in meshes:
        assert np.array_equal(np.unique(f), np.arange(len(v))), g
    att = next(s for s in sec.surfaces if s["kind"] == "attainability")
    frac = np.stack([surfaces.fractional_index(a.values, att["vertices"][:, d]) for d, a in enumerate(sec.axes)], 1)
    cv, cf, _ = surfaces.cluster(frac, np.asarray(att["faces"], np.int64), surfaces._lattice(sec.shape))
    want = (cv * np.array([*lay.spacing, lay.layer_gap])).astype(np.float32)[cf]  # (F, 3, 3)
    got = np.concatenate([v[f] for _, _, v, f in meshes])

    def rows(t):
        return t.reshape(len(t), -1)[np.lexsort(t.reshape(len(t), -1).T[::-1])]

    assert len(got) == len(want) and np.array_equal(rows(got), rows(want))
