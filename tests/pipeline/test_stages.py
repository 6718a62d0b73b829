"""The chain's stages and runner: keys follow the options each stage depends on, the
runner runs only what a result needs, a cache makes it compute only what changed."""

from dataclasses import replace

import pytest

from data_gen import displaced_sphere
from meshlab_vis.errors import OptionError
from meshlab_vis.pipeline.cache import StageCache
from meshlab_vis.pipeline.options import Options
from meshlab_vis.pipeline.stages import BY_NAME, LOD_STAGES, STAGES, LodResult, needed, run_stages, stage_keys
from meshlab_vis.progress import Progress

SMALL = Options(faces=200, res=64, samples=1, gutter=2)


@pytest.fixture(scope="module")
def high():
    return displaced_sphere(subdivisions=4, amplitude=0.02)[0]


def test_every_stage_reads_only_earlier_stages():
    seen = set()
    for stage in STAGES:
        assert set(stage.inputs) <= seen, stage.name
        assert set(stage.options) <= set(Options.__dataclass_fields__), stage.name
        seen.add(stage.name)
    assert LOD_STAGES == tuple(s.name for s in STAGES[:5])


def test_a_key_changes_with_the_options_upstream_and_only_those():
    base = stage_keys("mesh", SMALL)
    changed = {name for name, key in stage_keys("mesh", replace(SMALL, samples=4)).items() if key != base[name]}
    assert changed == {"bake", "render", "compare"}
    changed = {name for name, key in stage_keys("mesh", replace(SMALL, res=128)).items() if key != base[name]}
    assert changed == {"atlas", "tangents", "bake", "render", "compare"}
    assert all(k != base[n] for n, k in stage_keys("other mesh", SMALL).items())


def test_needed_walks_back_to_what_is_not_given():
    assert needed("bake") == list(LOD_STAGES)
    assert needed("bake", {"simplify": None, "atlas": None}) == ["hausdorff", "tangents", "bake"]
    assert needed("bake", {"simplify": None, "atlas": None, "hausdorff": None}) == ["tangents", "bake"]
    assert needed("hausdorff") == ["simplify", "hausdorff"]


def test_runner_times_every_stage_and_a_cache_computes_only_what_changed(high):
    cache = StageCache()
    progress = Progress(stream=None)
    first = run_stages(high, SMALL, until="bake", cache=cache, mesh_key="sphere", progress=progress)
    assert cache.ran == list(LOD_STAGES) and set(progress.timings) == set(LOD_STAGES)
    lod = LodResult.from_results(first)
    assert lod.low.n_faces <= 200 and lod.bake.normal_ts.shape == (64, 64, 3)
    again = run_stages(high, replace(SMALL, samples=4), until="bake", cache=cache, mesh_key="sphere")
    assert cache.ran == ["bake"] and again["atlas"] is first["atlas"]
    assert cache.plan("sphere", SMALL) == [] and cache.plan("sphere", replace(SMALL, faces=100)) == list(LOD_STAGES)


def test_given_results_are_not_computed(high):
    lod = LodResult.from_results(run_stages(high, SMALL, until="bake"))
    progress = Progress(stream=None)
    results = run_stages(high, replace(SMALL, cage=0.05), until="bake", progress=progress,
                         given={"simplify": lod.low, "atlas": lod.low, "hausdorff": None})
    assert set(progress.timings) == {"tangents", "bake"}
    assert results["bake"].normal_ts.shape == (64, 64, 3)


@pytest.mark.parametrize("options, needle", [
    (replace(SMALL, res=8), "map size between"),
    (replace(SMALL, samples=3), "square number"),
    (replace(SMALL, gutter=0), "--gutter 0"),
    (replace(SMALL, method="nope"), "unknown atlas method"),
    (replace(SMALL, view_size=10), "view size"),
    (replace(SMALL, frame_repeats=0), "--frames"),
    (replace(SMALL, cage=-1.0), "--cage"),
])
def test_options_refuse_bad_values_by_name(options, needle):
    with pytest.raises(OptionError, match=needle):
        options.validate()


def test_faces_are_checked_against_the_input_only_when_it_is_simplified(high):
    with pytest.raises(OptionError, match="ask for fewer faces"):
        replace(SMALL, faces=10**7).validate(high)
    replace(SMALL, faces=10**7).validate()  # no input: nothing to compare with
    assert BY_NAME["simplify"].options == ("faces",)


def test_the_original_view_renders_beside_the_chain_and_times_its_frames_after_it(high, monkeypatch):
    """The dense view starts with the chain, on its own thread; its timed frames wait
    until the chain needs it (after the bake), so the stages beside it do not slow them;
    its busy time is reported as "render high"."""
    import threading
    import time

    from meshlab_vis.render import offscreen

    events = {}
    real_time_frames = offscreen.time_frames

    def time_frames(window, **kw):
        events.setdefault("timed", time.perf_counter())
        return real_time_frames(window, **kw)

    def callback(stage, fraction, message):
        if fraction == 0.0:
            events.setdefault(f"{stage} start", (time.perf_counter(), threading.current_thread().name))
        if fraction == 1.0:
            events[f"{stage} end"] = time.perf_counter()

    monkeypatch.setattr(offscreen, "time_frames", time_frames)
    progress = Progress(callback, stream=None)
    results = run_stages(high, replace(SMALL, view_size=96, frame_repeats=1), progress=progress)
    assert results["render"]["high"] is results["original"]
    assert results["original"].frame_times_s and results["original"].depth is not None
    assert "render high" in progress.timings and "original" not in progress.timings
    assert events["timed"] >= events["bake end"]
    assert "render low start" in events and events["render low start"][0] >= events["timed"]


def test_a_failing_chain_leaves_no_background_render_behind(high):
    import threading

    from meshlab_vis.progress import Cancelled

    def callback(stage, fraction, message):
        if stage == "atlas":
            raise Cancelled("stop here")

    with pytest.raises(Cancelled):
        run_stages(high, replace(SMALL, view_size=96), progress=Progress(callback, stream=None))
    assert not [t for t in threading.enumerate() if t.name.startswith("original")]


def test_without_overlap_every_stage_runs_in_turn(high):
    progress = Progress(stream=None)
    results = run_stages(high, replace(SMALL, view_size=96, frame_repeats=1), progress=progress, overlap=False)
    assert results["render"]["high"].frame_times_s
    assert "render high" in progress.timings and "original" not in progress.timings
