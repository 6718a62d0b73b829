"""The chain of stages and its runner.

* :mod:`~meshlab_vis.pipeline.options`: the one options type, validated once.
* :mod:`~meshlab_vis.pipeline.stages`: the stages (simplify, hausdorff, atlas, tangents,
  bake, render, compare) and :func:`~meshlab_vis.pipeline.stages.run_stages`.
* :mod:`~meshlab_vis.pipeline.comparison`: the render and compare stages' functions.
* :mod:`~meshlab_vis.pipeline.demo`: the headline job and its numbers.
* :mod:`~meshlab_vis.pipeline.cache` / :mod:`~meshlab_vis.pipeline.disk_cache`: stage
  results kept in memory and on disk between runs.
"""
