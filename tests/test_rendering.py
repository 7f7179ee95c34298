import pickle

import mujoco
import numpy as np
import pytest

from baxter_imitate.world import rendering
from baxter_imitate.world.rendering import Renderer, RenderingError

RED_BOX_XML = """
<mujoco>
  <worldbody>
    <light pos="0 0 3"/>
    <geom type="plane" size="1 1 .1" rgba=".8 .8 .8 1"/>
    <geom type="box" size=".1 .1 .1" pos="0 0.3 .1" rgba="1 0 0 1"/>
    <site name="marker" pos="0 -0.3 0.2" size="0.1" rgba="0 0 1 1"/>
    <geom type="sphere" size="0.1" pos="0.4 -0.3 0.2" rgba="0 1 0 1" group="3"/>
    <camera name="top" pos="0 0 2"/>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def red_box():
    model = mujoco.MjModel.from_xml_string(RED_BOX_XML)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_image_orientation_top_left_origin(red_box):
    model, data = red_box
    with Renderer(model, 128, 128) as renderer:
        image = renderer.render(data, "top")
    assert image.shape == (128, 128, 3) and image.dtype == np.uint8
    # The camera looks down with +y up in the image: the red box at y=+0.3 is in the top half.
    top, bottom = image[41, 64], image[87, 64]
    assert top[0] > 200 and top[1] < 120 and top[2] < 120, top
    assert abs(int(bottom[0]) - int(bottom[1])) < 20, bottom


def test_sites_and_collision_geoms_are_hidden(red_box):
    model, data = red_box
    with Renderer(model, 128, 128) as renderer:
        image = renderer.render(data, "top")
    # where the blue site (0, -0.3, 0.2) and the green group-3 sphere (0.4, -0.3, 0.2) would
    # appear (pinhole projection, fovy 45), only the grey floor may be seen
    for row, col in [(90, 64), (90, 98)]:
        pixel = image[row, col].astype(int)
        assert pixel.max() - pixel.min() < 25, (row, col, pixel)


def test_same_state_same_bytes_and_presets_differ(red_box):
    model, data = red_box
    with Renderer(model, 64, 64) as a, Renderer(model, 64, 64) as b:
        assert a.render(data, "top").tobytes() == b.render(data, "top").tobytes()
    with Renderer(model, 64, 64, quality="pretty") as pretty:
        assert pretty.render(data, "top").shape == (64, 64, 3)


def test_context_is_lazy_and_close_is_reusable(red_box):
    model, data = red_box
    renderer = Renderer(model, 32, 32)
    assert renderer._gl is None  # nothing created before the first frame
    first = renderer.render(data, "top")
    renderer.close()
    renderer.close()  # closing twice is harmless
    again = renderer.render(data, "top")
    assert np.array_equal(first, again)
    clone = pickle.loads(pickle.dumps(renderer))  # e.g. sent to a worker process
    assert np.array_equal(clone.render(data, "top"), first)
    renderer.close()
    clone.close()


def test_bad_requests_raise_clear_errors(red_box):
    model, data = red_box
    with pytest.raises(ValueError, match="unknown render quality"):
        Renderer(model, quality="ultra")
    with Renderer(model, 32, 32) as renderer, pytest.raises(ValueError, match="cameras"):
        renderer.render(data, "nope")


def test_user_backend_is_respected_and_validated(monkeypatch):
    monkeypatch.setattr(rendering, "_selected_backend", None)
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    assert rendering.select_backend() == "osmesa"
    monkeypatch.setattr(rendering, "_selected_backend", None)
    monkeypatch.setenv("MUJOCO_GL", "vulkan")
    with pytest.raises(RenderingError, match="MUJOCO_GL='vulkan'"):
        rendering.select_backend()


def test_no_working_backend_names_the_fix(monkeypatch):
    monkeypatch.setattr(rendering, "_selected_backend", None)
    monkeypatch.setenv("MUJOCO_GL", "placeholder")
    monkeypatch.delenv("MUJOCO_GL")
    monkeypatch.setattr(rendering, "_probe_backend", lambda name: (False, "no display"))
    with pytest.raises(RenderingError, match="apt-get install"):
        rendering.select_backend()


def test_automatic_choice_is_exported(monkeypatch):
    monkeypatch.setattr(rendering, "_selected_backend", None)
    for var in ("MUJOCO_GL", "PYOPENGL_PLATFORM"):  # registered so that both are restored
        monkeypatch.setenv(var, "placeholder")
        monkeypatch.delenv(var)
    monkeypatch.setattr(rendering, "_probe_backend", lambda name: (name == "osmesa", "x"))
    assert rendering.select_backend() == "osmesa"
    import os

    assert os.environ["MUJOCO_GL"] == "osmesa"


def test_the_speed_benchmarks_stock_reference_renders_on_our_backend(red_box):
    """``benchmarks/speed.py``'s bare loop: mujoco's own Renderer, on the backend we chose.

    MuJoCo binds its Renderer's backend at its first import (here, before any was chosen:
    GLFW, which fails headless); the reference must render in a context of its own.
    """
    import warnings

    from benchmark_scripts import load_benchmark

    model, data = red_box
    speed = load_benchmark("speed")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # glfw warns where it cannot open a display
        renderer = speed.stock_renderer(model, 32)
        try:
            assert isinstance(renderer._gl_context, rendering.gl_context_class(
                rendering.select_backend()))  # fmt: skip
            renderer.update_scene(data, "top")
            frame = renderer.render()
        finally:
            renderer.close()
    assert frame.shape == (32, 32, 3) and (frame[..., 0] > 150).any()  # the red box
