"""The MU-GAN networks (Ren et al., "Multi-Scale Upsampling GAN Based Hole-Filling Framework
for High-Quality 3D Cultural Heritage Artifacts", Appl. Sci. 2022, Sec. 2.2 and Fig. 3-4).

The generator upsamples a point set by the ratio ``r`` = 2: feature extraction with
intra-level dense connections (kNN grouping in feature space, Wang et al. 2019), feature
expansion by the up-down-up unit (Li et al., PU-GAN 2019), and point reconstruction by
fully connected (per-point) layers. One generator serves all three input scales. The
discriminator (after PCN, Yuan et al. 2018) pools global features, fuses them with the
per-point features through self-attention and returns a confidence in [0, 1].

The generator keeps its features channels last, ``(batch, points, channels)`` (an edge
feature ``(batch, points, k, channels)``), so that every 1x1 convolution of its MLPs is one
matrix product without a copy (:func:`apply_channels_last`); the discriminator works on
``(batch, channels, points)``. Point sets enter as ``(batch, points, 3)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F

from .. import _core


@dataclass(frozen=True)
class NetworkConfig:
    """Widths of the networks (stored in every checkpoint)."""

    growth: int = 16          # channels each dense layer adds
    dense_blocks: int = 2     # feature-extraction blocks (kNN in feature space each)
    dense_layers: int = 2     # densely connected layers per block
    knn: int = 8              # neighbours of a point in feature space
    features: int = 48        # C, the per-point feature width after extraction
    ratio: int = 2            # r, the upsampling ratio
    disc_width: int = 32      # the discriminator's widest per-point layer

    def to_dict(self) -> dict:
        """Plain dictionary of the configuration (stored in checkpoints)."""
        return asdict(self)


def _mlp(widths, batch_norm: bool = True, last_activation: bool = True) -> nn.Sequential:
    """1x1 convolutions ``widths[0] -> ... -> widths[-1]`` with batch norm and ReLU."""
    layers = []
    for k, (a, b) in enumerate(zip(widths[:-1], widths[1:])):
        layers.append(nn.Conv1d(a, b, 1))
        if k < len(widths) - 2 or last_activation:
            if batch_norm:
                layers.append(nn.BatchNorm1d(b))
            layers.append(nn.ReLU(inplace=True))
    return nn.Sequential(*layers)


def _batch_norm_channels_last(norm: nn.Module, x: torch.Tensor) -> torch.Tensor:
    """The batch norm ``norm`` (1-D or 2-D) on ``x`` ``(..., C)`` with the channels last:
    every other position is one sample of the channel, as the norm counts them in
    ``(B, C, ...)``; the module itself runs (training statistics, momentum, running statistics)."""
    flat = x.reshape(-1, x.shape[-1])
    if isinstance(norm, nn.BatchNorm2d):
        flat = flat[:, :, None, None]
    return norm(flat).reshape(x.shape)


def apply_channels_last(layers, x: torch.Tensor) -> torch.Tensor:
    """``layers`` (1x1 convolutions, batch norms, ReLUs and sequences of them, as
    :func:`_mlp` makes them) applied to ``x`` ``(..., C)`` with the channels last: the
    function the modules compute on ``(B, C, ...)``, each convolution one ``F.linear``."""
    for layer in layers:
        if isinstance(layer, nn.Sequential):
            x = apply_channels_last(layer, x)
        elif isinstance(layer, (nn.Conv1d, nn.Conv2d)):
            x = F.linear(x, layer.weight.flatten(1), layer.bias)
        elif isinstance(layer, nn.modules.batchnorm._BatchNorm):
            x = _batch_norm_channels_last(layer, x)
        else:
            x = layer(x)
    return x


def knn_in_feature_space(features: torch.Tensor, k: int) -> torch.Tensor:
    """Indices ``(B, n, k)`` of the ``k`` nearest points of every point by the distance of
    its features ``(B, n, C)`` (the point itself included), ranked by ``|f_j|^2 - 2 f_i . f_j``
    (the squared distance less ``|f_i|^2``, which is the same along a row) - one batched
    product, no square root. On the CPU the ``k`` smallest of each row are picked by the
    core (``_core.k_smallest_per_row``, a few times faster than ``torch.topk`` there),
    elsewhere by ``topk``: the same set up to ties at the k-th (the blocks max-pool over
    it, so its order does not matter)."""
    b, n, _ = features.shape
    k = min(k, n)
    ranking = torch.baddbmm(features.square().sum(-1).unsqueeze(1), features, features.transpose(1, 2), alpha=-2)
    if ranking.device.type != "cpu":
        return ranking.topk(k, dim=-1, largest=False).indices
    return torch.from_numpy(_core.k_smallest_per_row(ranking.detach().reshape(b * n, n).numpy(), k)).reshape(b, n, k)


def group_neighbours(features: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """``features`` ``(B, n, C)`` gathered at ``index`` ``(B, n, k)`` -> ``(B, n, k, C)``."""
    b, n, c = features.shape
    rows = index + torch.arange(b, device=index.device).reshape(b, 1, 1) * n
    return features.reshape(b * n, c)[rows.reshape(-1)].reshape(*index.shape, c)


class DenseEdgeBlock(nn.Module):
    """One feature-extraction block with intra-level dense connections: the neighbourhood is
    found in feature space, edge features ``[f_i, f_j - f_i]`` go through densely connected
    MLPs and are max-pooled over the neighbours.

    Every layer is linear in its input, so the part of it that acts on the point's own
    feature ``f_i`` (the same for all ``k`` neighbours) is computed once per point and only
    the rest per edge: the first layer's ``W [f_i, f_j - f_i] = (W_i - W_j) f_i + W_j f_j``
    projects the features before they are grouped (as DGCNN implementations do), the
    dense layers take ``f_i``'s share per point. The same function as the plain edge
    convolution, with a fraction of its work."""

    def __init__(self, in_channels: int, growth: int, knn: int, layers: int = 3):
        super().__init__()
        self.knn, self.growth = knn, growth
        self.first = nn.Sequential(nn.Conv2d(2 * in_channels, growth, 1), nn.BatchNorm2d(growth), nn.ReLU(inplace=True))
        self.dense = nn.ModuleList(
            nn.Sequential(nn.Conv2d(in_channels + growth * (i + 1), growth, 1), nn.BatchNorm2d(growth),
                          nn.ReLU(inplace=True))
            for i in range(layers - 1)
        )
        self.out_channels = in_channels + growth * layers

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point features ``(batch, points, channels)``."""
        c = features.shape[-1]
        index = knn_in_feature_space(features, self.knn)
        conv = self.first[0]
        w = conv.weight[:, :, 0, 0]                                      # (growth, 2 C): [W_i | W_j]
        own = F.linear(features, w[:, :c] - w[:, c:], conv.bias)
        grouped = group_neighbours(F.linear(features, w[:, c:]), index)  # (B, n, k, growth)
        edges = [apply_channels_last(list(self.first)[1:], grouped + own.unsqueeze(2))]   # per-edge, newest first
        # a dense layer's input is [its predecessors' outputs, f_i]: one product per part, f_i's per point
        for layer in self.dense:
            conv = layer[0]
            w = conv.weight[:, :, 0, 0]
            out = F.linear(features, w[:, -c:], conv.bias).unsqueeze(2)
            for j, edge in enumerate(edges):
                out = out + F.linear(edge, w[:, j * self.growth:(j + 1) * self.growth])
            edges.insert(0, apply_channels_last(list(layer)[1:], out))
        return torch.cat([edge.amax(2) for edge in edges] + [features], -1)


class UpUnit(nn.Module):
    """The "up" operator: each point feature is repeated ``r`` times, tagged with a 2-D grid
    code, and refined by an MLP (PU-GAN's up-feature operator; its self-attention is left
    out of the generator to keep it fast on a CPU - the discriminator has one)."""

    def __init__(self, channels: int, ratio: int):
        super().__init__()
        self.ratio = ratio
        grid = torch.linspace(-0.2, 0.2, ratio)
        self.register_buffer("code", torch.stack([grid, grid.flip(0)], 0))   # (2, r)
        self.mlp = _mlp([channels + 2, channels, channels])

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point features ``(batch, points, channels)``; the
        ``r`` copies of a point follow each other."""
        b, n, c = features.shape
        conv = self.mlp[0]
        w = conv.weight[:, :, 0]
        # the first layer on [f repeated r times, code]: W_f f once per point plus W_code code once per copy
        per_point = F.linear(features, w[:, :c])                            # (B, n, C')
        per_copy = (w[:, c:] @ self.code + conv.bias.unsqueeze(-1)).T       # (r, C')
        first = (per_point.unsqueeze(2) + per_copy).reshape(b, n * self.ratio, -1)
        return apply_channels_last(list(self.mlp)[1:], first)


class DownUnit(nn.Module):
    """The "down" operator: the ``r`` features of each point are concatenated and reduced."""

    def __init__(self, channels: int, ratio: int):
        super().__init__()
        self.ratio = ratio
        self.mlp = _mlp([channels * ratio, channels, channels])

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point features ``(batch, points, channels)``,
        the ``r`` copies of a point one after the other; a point's input is its copies'
        features one after the other."""
        b, rn, c = features.shape
        return apply_channels_last(self.mlp, features.reshape(b, rn // self.ratio, self.ratio * c))


class SelfAttention(nn.Module):
    """Self-attention over the points (SAGAN-style, with a learned residual weight)."""

    def __init__(self, channels: int):
        super().__init__()
        inner = max(channels // 4, 4)
        self.query = nn.Conv1d(channels, inner, 1)
        self.key = nn.Conv1d(channels, inner, 1)
        self.value = nn.Conv1d(channels, channels, 1)
        self.gamma = nn.Parameter(torch.zeros(1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point features ``(batch, channels, points)``."""
        q = self.query(x).transpose(1, 2)                     # (B, n, c')
        k = self.key(x)                                       # (B, c', n)
        weights = torch.softmax(q @ k / k.shape[1] ** 0.5, dim=-1)
        return x + self.gamma * (self.value(x) @ weights.transpose(1, 2))


class Generator(nn.Module):
    """Point set ``(B, n, 3)`` -> dense point set ``(B, r n, 3)``."""

    def __init__(self, config: NetworkConfig = NetworkConfig()):
        super().__init__()
        self.config = config
        g = config.growth
        self.lift = _mlp([3, g])
        blocks, channels = [], g
        for _ in range(config.dense_blocks):
            block = DenseEdgeBlock(channels, g, config.knn, config.dense_layers)
            blocks.append(block)
            channels = block.out_channels
        self.blocks = nn.ModuleList(blocks)
        # every level's output (dense connections between levels) and the patch's global feature
        level_channels = g + sum(b.out_channels for b in self.blocks)
        self.reduce = _mlp([2 * level_channels, config.features])
        c = config.features
        self.up1 = UpUnit(c, config.ratio)
        self.down = DownUnit(c, config.ratio)
        self.up2 = UpUnit(c, config.ratio)
        self.reconstruct = nn.Sequential(_mlp([c, 32]), nn.Conv1d(32, 3, 1))

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point sets ``(batch, points, 3)``."""
        f = apply_channels_last(self.lift, points)                          # (B, n, growth)
        levels = [f]
        for block in self.blocks:
            f = block(f)
            levels.append(f)
        local = torch.cat(levels, -1)
        # reduce [local, the patch's global feature]: the global feature's share once per patch
        conv, k = self.reduce[0], local.shape[-1]
        w = conv.weight[:, :, 0]
        f = F.linear(local, w[:, :k], conv.bias) + F.linear(local.amax(1, keepdim=True), w[:, k:])
        f = apply_channels_last(list(self.reduce)[1:], f)
        # up-down-up: expand, project back, expand the residual, add
        up = self.up1(f)
        residual = self.up2(self.down(up) - f)
        expanded = up + residual
        offsets = apply_channels_last(self.reconstruct, expanded)          # (B, r n, 3)
        return points.repeat_interleave(self.config.ratio, dim=1) + offsets


class Discriminator(nn.Module):
    """Point set ``(B, n, 3)`` -> confidence ``(B,)`` in [0, 1] that it is a real patch."""

    def __init__(self, config: NetworkConfig = NetworkConfig()):
        super().__init__()
        w = config.disc_width
        self.local = _mlp([3, w // 2, w], batch_norm=False)
        self.fuse = _mlp([2 * w, w, w], batch_norm=False)
        self.attention = SelfAttention(w)
        self.head = _mlp([w, w, 2 * w], batch_norm=False)
        self.score = nn.Sequential(nn.Linear(2 * w, w), nn.ReLU(inplace=True), nn.Linear(w, 1))

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point features ``(batch, channels, points)``."""
        f = self.local(points.transpose(1, 2))
        g = f.max(-1, keepdim=True).values.expand_as(f)
        f = self.attention(self.fuse(torch.cat([f, g], 1)))
        pooled = self.head(f).max(-1).values
        return torch.sigmoid(self.score(pooled)).squeeze(-1)
