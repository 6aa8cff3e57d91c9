"""Learned completion (MU-GAN, holefill_rs.learn): shapes, training, determinism,
checkpoints, the shipped model's accuracy on a sphere, bad input, point clouds."""

from __future__ import annotations

import json

import numpy as np
import pytest

from holefill_rs import MeshError, _core

from conftest import run_cli

torch = pytest.importorskip("torch", reason="PyTorch is not installed (pip install 'holefill[learn]')")

from holefill_rs import learn  # noqa: E402
from holefill_rs.learn.data import generated_shape, make_patch_set  # noqa: E402
from holefill_rs.learn.train import Trainer  # noqa: E402

torch.set_num_threads(1)


def sphere_cap(n: int, angle: float, rng) -> np.ndarray:
    """``n`` points uniform on the cap of the unit sphere within ``angle`` of +z."""
    z = rng.uniform(np.cos(angle), 1.0, n)
    phi = rng.uniform(0, 2 * np.pi, n)
    s = np.sqrt(1 - z * z)
    return np.c_[s * np.cos(phi), s * np.sin(phi), z]


def sphere_cloud(n: int, rng) -> np.ndarray:
    p = rng.standard_normal((n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


@pytest.fixture(scope="module")
def tiny_patches():
    rng = np.random.default_rng(3)
    shapes = [(f"s{k}", *generated_shape(kind, rng)) for k, kind in enumerate(("sphere", "torus", "waves"))]
    return make_patch_set(shapes, 4, 128, seed=5, dense_points=8000)


def tiny_model(seed: int = 0, patch_points: int = 128):
    return learn.new_model(learn.NetworkConfig(), learn.TrainConfig(patch_points=patch_points, batch_size=4, seed=seed,
                                                                    learning_rate=1e-3))


def test_generator_output_shapes_for_every_input_size():
    model = tiny_model()
    model.generator.eval()
    with torch.no_grad():
        for n in (1024, 512, 256, 64, 16):   # P1, P2, P3 of N = 2048, and small inputs
            assert model.generator(torch.randn(2, n, 3)).shape == (2, 2 * n, 3)
        assert model.discriminator(torch.randn(3, 100, 3)).shape == (3,)
    rng = np.random.default_rng(0)
    for n in (16, 37, 64, 65, 200, 1024):   # the tiny model's training input is 64 points
        pts = sphere_cap(n, 0.5, rng)
        local, parts, out = (f(pts, model) for f in (learn.upsample_locally, learn.complete_in_parts, learn.complete_patch))
        assert local.shape == parts.shape == (2 * n, 3) and np.isfinite(out).all()
        # the local upsampling first, then only points of the whole-patch completion
        assert np.array_equal(out[: 2 * n], local)
        assert len(out) == 2 * n if n <= model.input_points else 2 * n <= len(out) <= 4 * n
        assert all(any(np.array_equal(p, q) for q in parts) for p in out[2 * n:])


@pytest.mark.parametrize("training", [True, False])
def test_generator_layers_compute_the_plain_edge_convolution_and_up_down_units(training):
    """The generator's blocks split their first layers into a per-point and a per-edge part
    and keep the channels last (docs/LEARNED.md, "Inference time"); they must compute what
    the plain layers compute on ``(B, C, n)``: the MLP on ``[f_i, f_j - f_i]`` of the
    feature-space neighbours, max-pooled, the MLP on ``[f repeated r times, grid code]``,
    and the MLP on a point's ``r`` copies concatenated - in training mode (batch
    statistics) and in evaluation."""
    from holefill_rs.learn.model import group_neighbours, knn_in_feature_space

    model = tiny_model(seed=3)
    generator = model.generator.train(training)
    if not training:   # running statistics other than the initial ones
        with torch.no_grad():
            for m in generator.modules():
                if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
                    m.running_mean.uniform_(-0.5, 0.5)
                    m.running_var.uniform_(0.5, 2.0)
    features = torch.randn(3, 50, 16)                                      # (B, n, C)
    block = generator.blocks[0]
    neighbours = group_neighbours(features, knn_in_feature_space(features, block.knn)).permute(0, 3, 1, 2)
    centre = features.transpose(1, 2).unsqueeze(-1).expand_as(neighbours)   # (B, C, n, k)
    y = torch.cat([block.first(torch.cat([centre, neighbours - centre], 1)), centre], 1)
    for layer in block.dense:
        y = torch.cat([layer(y), y], 1)
    assert torch.allclose(block(features), y.max(-1).values.transpose(1, 2), atol=1e-5)
    up, f = generator.up1, torch.randn(3, 50, model.network.features)
    code = up.code.repeat(1, 50).unsqueeze(0).expand(3, 2, 100)
    plain = up.mlp(torch.cat([f.transpose(1, 2).repeat_interleave(up.ratio, dim=2), code], 1))
    assert torch.allclose(up(f), plain.transpose(1, 2), atol=1e-5)
    down, copies = generator.down, torch.randn(3, 100, model.network.features)
    plain = down.mlp(torch.cat([copies.transpose(1, 2)[:, :, j::down.ratio] for j in range(down.ratio)], 1))
    assert torch.allclose(down(copies), plain.transpose(1, 2), atol=1e-5)


def test_feature_space_neighbours_are_the_k_smallest_of_the_ranking():
    """The core's selection (CPU) picks the same neighbours as ``torch.topk``."""
    from holefill_rs.learn.model import knn_in_feature_space

    features = torch.randn(4, 130, 24, generator=torch.Generator().manual_seed(0))
    ranking = torch.cdist(features, features)
    expected = ranking.topk(8, dim=-1, largest=False).indices
    assert torch.equal(knn_in_feature_space(features, 8).sort(-1).values, expected.sort(-1).values)
    assert knn_in_feature_space(features[:, :5], 8).shape == (4, 5, 5)   # k capped at the points


def test_compact_blocks_split_the_points_into_near_equal_blocks():
    rng = np.random.default_rng(4)
    pts = sphere_cap(1000, 0.6, rng)
    for count in (1, 3, 7, 12):
        blocks = learn.compact_blocks(pts, count)
        assert len(blocks) == count
        assert np.array_equal(np.sort(np.concatenate(blocks)), np.arange(1000))
        assert max(map(len, blocks)) - min(map(len, blocks)) <= 1
    # compact: every block lies well within the patch's radius (a random split would span it all)
    radius = [np.linalg.norm(pts[b] - pts[b].mean(0), axis=1).max() for b in learn.compact_blocks(pts, 12)]
    assert max(radius) < 0.7 * np.linalg.norm(pts - pts.mean(0), axis=1).max()


def test_discriminator_confidence_is_in_unit_interval():
    model = tiny_model()
    c = model.discriminator(torch.randn(4, 64, 3) * 10)
    assert ((c >= 0) & (c <= 1)).all()


def test_training_step_on_a_tiny_batch_lowers_the_loss(tiny_patches):
    model = tiny_model()
    trainer = Trainer(model, tiny_patches)
    index = np.arange(4)
    losses = [trainer.step(index) for _ in range(25)]
    before = losses[0]["rec"]
    after = np.mean([x["rec"] for x in losses[-5:]])
    assert after < 0.8 * before, (before, after)
    assert np.mean([x["total"] for x in losses[-5:]]) < losses[0]["total"]


def test_reconstruction_loss_spacing_weighting_weighs_the_scales_alike():
    """Independent uniform samples of one square at the three scales' densities are equally
    good reconstructions; their Chamfer distances grow about 2x per coarser scale (the
    squared spacing), the spacing-normalised terms of the loss stay alike."""
    from holefill_rs.learn.train import chamfer_distance, reconstruction_loss

    rng = np.random.default_rng(9)
    square = lambda m: torch.from_numpy(np.c_[rng.random((8, m, 2)).reshape(-1, 2),  # noqa: E731
                                              np.zeros(8 * m)].reshape(8, m, 3).astype(np.float32))
    pairs = [(square(m), square(m)) for m in (1024, 512, 256)]
    raw = [float(chamfer_distance(o, g).mean()) for o, g in pairs]
    finest = pairs[0][1]   # a perfect finest scale: the loss is the coarser scale's weighted term alone
    weighted = [raw[0]] + [float(reconstruction_loss([finest, o], [finest, g], "spacing")) for o, g in pairs[1:]]
    assert 1.6 < raw[1] / raw[0] < 2.5 and 1.6 < raw[2] / raw[1] < 2.5, raw
    assert max(weighted) / min(weighted) < 1.3, weighted
    outputs, truths = [o for o, _ in pairs], [g for _, g in pairs]
    assert float(reconstruction_loss(outputs, truths)) == pytest.approx(sum(raw), rel=1e-5)   # the paper's sum
    finest_up = float(reconstruction_loss(outputs, truths, "finest"))   # weights 1, 1/4, 1/16
    assert finest_up == pytest.approx(raw[0] + raw[1] / 4 + raw[2] / 16, rel=1e-5)
    o, g = pairs[0]
    for weighting in ("sum", "spacing", "finest"):   # SU-GAN: its plain Chamfer distance either way
        assert float(reconstruction_loss([o], [g], weighting)) == pytest.approx(raw[0])
    with pytest.raises(MeshError, match="scale weighting"):
        reconstruction_loss([o], [g], "magic")


def test_batch_norm_running_statistics_are_those_of_p1_alone(tiny_patches):
    """A MU-GAN step normalises every scale by its batch's statistics but keeps the running
    statistics (used in evaluation, where the generator sees P1-sized inputs) of P1 alone."""
    import copy

    from holefill_rs.learn.data import training_batch

    model = learn.new_model(learn.NetworkConfig(), learn.TrainConfig(patch_points=128, batch_size=4, seed=2, scales=3))
    reference = copy.deepcopy(model.generator).train()
    index = np.arange(4)
    Trainer(model, tiny_patches).step(index)
    inputs, _ = training_batch(tiny_patches, index, np.random.default_rng(2))   # the trainer's first batch
    with torch.no_grad():
        reference(torch.from_numpy(inputs[0]))
    for (name, after), expected in zip(model.generator.named_buffers(), reference.buffers()):
        if "running" in name:
            assert torch.allclose(after, expected, atol=1e-6), name


def test_fixed_seed_gives_the_same_weights(tiny_patches):
    states = []
    for _ in range(2):
        model = tiny_model(seed=7)
        trainer = Trainer(model, tiny_patches)
        for _ in range(3):
            trainer.step()
        states.append(model.generator.state_dict())
    assert states[0].keys() == states[1].keys()
    for key in states[0]:
        assert torch.equal(states[0][key], states[1][key]), key
    other = tiny_model(seed=8).generator.state_dict()
    assert any(not torch.equal(states[0][k], other[k]) for k in other if other[k].is_floating_point())


def test_checkpoint_round_trips(tmp_path, tiny_patches):
    model = tiny_model()
    trainer = Trainer(model, tiny_patches)
    trainer.step()
    model.record["note"] = "round trip"
    path = tmp_path / "m.pt"
    model.save(path)
    loaded = learn.load_model(path)
    assert loaded.network == model.network and loaded.train == model.train and loaded.record == model.record
    x = torch.from_numpy(sphere_cap(100, 0.5, np.random.default_rng(1)).astype(np.float32))[None]
    model.generator.eval()
    with torch.no_grad():
        assert torch.equal(model.generator(x), loaded.generator(x))
    (tmp_path / "bad.pt").write_bytes(b"not a model")
    with pytest.raises(MeshError, match="bad.pt"):
        learn.load_model(tmp_path / "bad.pt")


def test_training_can_start_from_a_checkpoint(tmp_path, tiny_patches):
    """MU-GAN fine-tuned from SU-GAN's weights: the new model starts with the checkpoint's
    weights; a checkpoint of another patch size is refused."""
    source = tiny_model(seed=1)
    Trainer(source, tiny_patches).step()
    source.save(tmp_path / "su.pt")
    model = learn.start_from(tiny_model(seed=2), tmp_path / "su.pt")
    for net, other in ((model.generator, source.generator), (model.discriminator, source.discriminator)):
        mine, theirs = net.state_dict(), other.state_dict()
        assert all(torch.equal(mine[k], theirs[k]) for k in theirs)
    with pytest.raises(MeshError, match="su.pt"):
        learn.start_from(tiny_model(patch_points=256), tmp_path / "su.pt")


def test_shipped_model_completes_a_sphere_patch_with_a_hole():
    """Acceptance: every completed point inside the hole lies within 0.05 of the unit sphere."""
    rng = np.random.default_rng(11)
    patch = sphere_cap(learn.PATCH_POINTS, 0.6, rng)
    hole_angle = 0.25
    inside = np.arccos(np.clip(patch[:, 2], -1, 1)) < hole_angle
    holed = patch[~inside]
    dense = learn.complete_patch(holed)
    in_hole = np.arccos(np.clip(dense[:, 2] / np.linalg.norm(dense, axis=1), -1, 1)) < hole_angle
    # the completion puts points into the hole (about as many as the hole had, at 2x density)
    assert in_hole.sum() >= 0.5 * inside.sum(), (in_hole.sum(), inside.sum())
    error = np.abs(np.linalg.norm(dense[in_hole], axis=1) - 1)
    assert error.max() <= 0.05, error.max()


@pytest.mark.parametrize("bad, message", [
    (np.zeros((0, 3)), "empty"),
    (np.array([[0.0, np.nan, 0.0]] * 40), "non-finite"),
    (np.zeros((10, 3)), "at least 16"),
    (np.zeros((40, 2)), "shape"),
])
def test_bad_input_gives_mesh_error(bad, message):
    model = tiny_model()
    with pytest.raises(MeshError, match=message):
        learn.complete_patch(bad, model)
    with pytest.raises(MeshError, match=message):
        learn.fill_point_cloud(bad, model)


def test_hole_rims_find_the_hole_of_a_sphere_cloud_and_none_on_a_closed_one():
    rng = np.random.default_rng(2)
    cloud = sphere_cloud(6000, rng)
    assert learn.hole_rims(cloud) == []
    holed = cloud[cloud[:, 2] < 0.9]
    rims = learn.hole_rims(holed)
    assert len(rims) == 1
    assert np.all(holed[rims[0], 2] > 0.75)


def test_fill_point_cloud_keeps_the_input_and_adds_points_on_the_sphere():
    rng = np.random.default_rng(4)
    cloud = sphere_cloud(30000, rng)
    holed = cloud[cloud[:, 2] < 0.97]
    filled, report = learn.fill_point_cloud(holed)
    assert np.array_equal(filled[: len(holed)], holed)
    assert len(report.holes) == 1 and report.holes[0].status == "filled"
    added = filled[len(holed):]
    assert len(added) == report.holes[0].added_points > 0
    assert np.all(added[:, 2] > 0.9)
    assert np.abs(np.linalg.norm(added, axis=1) - 1).max() <= 0.05


def test_points_command_writes_cloud_and_report(tmp_path):
    rng = np.random.default_rng(5)
    cloud = sphere_cloud(8000, rng)
    holed = cloud[cloud[:, 2] < 0.93]
    src = tmp_path / "in.ply"
    learn.save_points(src, holed)
    assert np.array_equal(learn.load_points(src), holed)
    out, rep = tmp_path / "out.ply", tmp_path / "r.json"
    done = run_cli("points", src, "-o", out, "--report", rep)
    assert done.returncode == 0, done.stderr
    filled = learn.load_points(out)
    report = json.loads(rep.read_text())
    assert np.array_equal(filled[: len(holed)], holed)
    assert report["output_points"] == len(filled) > len(holed)
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n0\n1\n")
    done = run_cli("points", bad, "-o", tmp_path / "x.ply")
    assert done.returncode == 2 and done.stderr.startswith("holefill: error:") and "Traceback" not in done.stderr
    assert not (tmp_path / "x.ply").exists()


def test_rust_neighbours_and_sampling_match_brute_force():
    rng = np.random.default_rng(6)
    pts = rng.random((3000, 3))
    queries = rng.random((50, 3))
    got = _core.k_nearest(pts, queries, 5)
    d = np.linalg.norm(queries[:, None] - pts[None], axis=2)
    assert np.array_equal(got, np.argsort(d, axis=1, kind="stable")[:, :5])
    order = _core.farthest_point_sampling(pts, 100, 0)
    assert len(set(order.tolist())) == 100 and order[0] == 0
    with pytest.raises(MeshError):
        _core.k_nearest(np.array([[np.nan, 0, 0]]), queries, 1)
    with pytest.raises(MeshError):
        _core.farthest_point_sampling(pts, 4000)


def test_fill_holes_guided_by_the_learned_completion_stays_valid():
    import trimesh

    import holefill_rs as hf

    sphere = trimesh.creation.icosphere(4)
    v, f = sphere.vertices, sphere.faces
    holed = f[~(v[f][:, :, 2] > 0.95).any(1)]
    (gv, gf), report = hf.fill_holes((v, holed), guide="learned")
    assert report.filled == 1 and report.left_open == 0
    assert np.array_equal(gv[: report.input_vertices], v[: report.input_vertices])
    assert _core.self_intersections(gv, gf) == 0
    assert len(gv) > report.input_vertices
    assert np.abs(np.linalg.norm(gv[report.input_vertices:], axis=1) - 1).max() <= 0.05
    edges = np.sort(np.concatenate([gf[:, [0, 1]], gf[:, [1, 2]], gf[:, [2, 0]]]), axis=1)
    assert np.all(np.unique(edges, axis=0, return_counts=True)[1] == 2)   # closed
    with pytest.raises(MeshError, match="unknown guide"):
        hf.fill_holes((v, holed), guide="magic")
