"""The MU-GAN networks (Ren et al., "Multi-Scale Upsampling GAN Based Hole-Filling Framework
for High-Quality 3D Cultural Heritage Artifacts", Appl. Sci. 2022, Sec. 2.2 and Fig. 3-4).

The generator upsamples a point set by the ratio ``r`` = 2: feature extraction with
intra-level dense connections (kNN grouping in feature space, Wang et al. 2019), feature
expansion by the up-down-up unit (Li et al., PU-GAN 2019), and point reconstruction by
fully connected (per-point) layers. One generator serves all three input scales. The
discriminator (after PCN, Yuan et al. 2018) pools global features, fuses them with the
per-point features through self-attention and returns a confidence in [0, 1].

Tensors are ``(batch, channels, points)``; point sets enter as ``(batch, points, 3)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F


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


def knn_in_feature_space(features: torch.Tensor, k: int) -> torch.Tensor:
    """Indices ``(B, n, k)`` of the ``k`` nearest points of every point by feature distance
    (the point itself included), ranked by ``|f_j|^2 - 2 f_i . f_j`` (the squared distance
    less ``|f_i|^2``, which is the same along a row) - one batched product, no square root."""
    f = features.transpose(1, 2)                         # (B, n, C)
    ranking = torch.baddbmm(f.square().sum(-1).unsqueeze(1), f, features, alpha=-2)   # (B, n, n)
    return ranking.topk(min(k, f.shape[1]), dim=-1, largest=False).indices


def _group(features: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """``features`` (B, C, n) gathered at ``index`` (B, n, k) -> (B, C, n, k)."""
    b, c, n = features.shape
    k = index.shape[-1]
    flat = index.reshape(b, 1, n * k).expand(b, c, n * k)
    return features.gather(2, flat).reshape(b, c, n, k)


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
        """The module applied to a batch of point features ``(batch, channels, points)``."""
        c = features.shape[1]
        index = knn_in_feature_space(features, self.knn)
        conv = self.first[0]
        w = conv.weight[:, :, 0, 0]                                      # (growth, 2 C): [W_i | W_j]
        own = F.conv1d(features, (w[:, :c] - w[:, c:]).unsqueeze(-1), conv.bias)
        grouped = _group(F.conv1d(features, w[:, c:].unsqueeze(-1)), index)      # (B, growth, n, k)
        edges = [self.first[1:](grouped + own.unsqueeze(-1))]            # per-edge outputs, newest first
        # a dense layer's input is [its predecessors' outputs, f_i]: one convolution per part, f_i's per point
        for layer in self.dense:
            conv = layer[0]
            w = conv.weight[:, :, 0, 0]
            out = F.conv1d(features, w[:, -c:].unsqueeze(-1), conv.bias).unsqueeze(-1)
            for j, edge in enumerate(edges):
                out = out + F.conv2d(edge, w[:, j * self.growth:(j + 1) * self.growth, None, None])
            edges.insert(0, layer[1:](out))
        return torch.cat([edge.max(-1).values for edge in edges] + [features], 1)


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
        """The module applied to a batch of point features ``(batch, channels, points)``."""
        b, c, n = features.shape
        conv = self.mlp[0]
        w = conv.weight[:, :, 0]
        # the first layer on [f repeated r times, code]: W_f f once per point plus W_code code once per copy
        per_point = F.conv1d(features, w[:, :c].unsqueeze(-1))              # (B, C', n)
        per_copy = w[:, c:] @ self.code + conv.bias.unsqueeze(-1)           # (C', r)
        first = (per_point.unsqueeze(-1) + per_copy.unsqueeze(1)).reshape(b, -1, n * self.ratio)
        return self.mlp[1:](first)


class DownUnit(nn.Module):
    """The "down" operator: the ``r`` features of each point are concatenated and reduced."""

    def __init__(self, channels: int, ratio: int):
        super().__init__()
        self.ratio = ratio
        self.mlp = _mlp([channels * ratio, channels, channels])

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """The module applied to a batch of point features ``(batch, channels, points)``."""
        b, c, rn = features.shape
        n = rn // self.ratio
        grouped = features.reshape(b, c, n, self.ratio).permute(0, 3, 1, 2).reshape(b, self.ratio * c, n)
        return self.mlp(grouped)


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
        """The module applied to a batch of point features ``(batch, channels, points)``."""
        x = points.transpose(1, 2)                                          # (B, 3, n)
        f = self.lift(x)
        levels = [f]
        for block in self.blocks:
            f = block(f)
            levels.append(f)
        local = torch.cat(levels, 1)
        # reduce [local, the patch's global feature]: the global feature's share once per patch
        conv, k = self.reduce[0], local.shape[1]
        w = conv.weight[:, :, 0]
        f = F.conv1d(local, w[:, :k].unsqueeze(-1), conv.bias) + w[:, k:] @ local.max(-1, keepdim=True).values
        f = self.reduce[1:](f)
        # up-down-up: expand, project back, expand the residual, add
        up = self.up1(f)
        residual = self.up2(self.down(up) - f)
        expanded = up + residual
        offsets = self.reconstruct(expanded)                                # (B, 3, r n)
        base = x.repeat_interleave(self.config.ratio, dim=2)
        return (base + offsets).transpose(1, 2)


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
