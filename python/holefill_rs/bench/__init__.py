"""The parts of the side-by-side benchmark that :mod:`holefill_rs.benchmark` drives.

- ``profile``: what a run measures (models, ratios, seeds, sizes); ``meshes``: the models,
  their variants and the generated meshes; ``cases``: the holes cut from them.
- ``peers``: this project and each peer behind one :class:`~holefill_rs.bench.peers.Tool`
  (registered by name in :mod:`holefill_rs.evaluate`); ``workers``: one process per tool group.
- ``metrics``: accuracy against the ground truth and breakage checks; ``accuracy`` and
  ``scaling``: the two runs over the tools.
- ``report``, ``plots``, ``numbers``: the report writer (``docs/BENCHMARKS.md``, PNG plots,
  CSV); ``io_speed``, ``repair``, ``scale``, ``batch``: the report's further sections, the
  last two also runnable alone (``python -m holefill_rs.bench.scale``,
  ``python -m holefill_rs.bench.batch``).

Nothing is imported here, so that importing one part does not import the others.
"""
