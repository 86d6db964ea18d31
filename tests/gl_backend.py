"""Whether MuJoCo can render offscreen here; render tests skip with the reason when it cannot."""

import os

import mujoco  # with the MUJOCO_GL that conftest.py set


def _offscreen_rendering_failure() -> str | None:
    try:
        renderer = mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), height=8, width=8)
    except Exception as error:  # any backend failure (missing library, no display, no device) means no rendering
        return (
            f"MuJoCo offscreen rendering unavailable with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} ({error!r}); "
            "on Debian/Ubuntu: apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0"
        )
    renderer.close()
    return None


NO_GL_REASON = _offscreen_rendering_failure()
