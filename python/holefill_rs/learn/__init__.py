"""Learned point-patch completion: MU-GAN (Ren et al., "Multi-Scale Upsampling GAN Based
Hole-Filling Framework for High-Quality 3D Cultural Heritage Artifacts", Appl. Sci. 2022).

Needs PyTorch (``pip install "holefill[learn]"``); ``import holefill_rs`` does not, and the
names below load torch on first use (a one-line :class:`MeshError` where it is missing).

>>> from holefill_rs import learn                          # doctest: +SKIP
>>> dense = learn.complete_patch(patch_points)             # (2 n, 3)  # doctest: +SKIP
>>> filled, report = learn.fill_point_cloud(cloud)         # doctest: +SKIP
"""

from ..errors import MeshError

#: public name -> the submodule that defines it
_LAZY = {
    **{name: "complete" for name in ("PATCH_POINTS", "complete_in_parts", "complete_patch", "default_model", "fill_point_cloud",
                                              "hole_rims", "upsample_locally", "compact_blocks")},
    **{name: "model" for name in ("Discriminator", "Generator", "NetworkConfig")},
    **{name: "train" for name in ("Model", "TrainConfig", "chamfer_distance", "load_model", "new_model", "start_from", "train_model")},
    **{name: "cloud" for name in ("load_points", "save_points")},
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'holefill_rs.learn' has no attribute {name!r}")
    try:
        value = getattr(__import__(f"{__name__}.{module}", fromlist=[name]), name)
    except ModuleNotFoundError as exc:
        if exc.name == "torch":
            raise MeshError('learned completion needs PyTorch: pip install "holefill[learn]"') from None
        raise
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
