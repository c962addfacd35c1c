"""The Python module as a user imports it: renders equal to the command line's, errors with
its messages and JSON paths, the lab's metrics, the GIL released while rendering.

Run by ctest with Debian's /usr/bin/python3, PYTHONPATH=<build>/python and SHADELAB_BINARY
set to the command (tests/CMakeLists.txt)."""

import json
import os
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np

import shadelab

BINARY = os.environ["SHADELAB_BINARY"]


def run_cli(*args):
    return subprocess.run([BINARY, *args], capture_output=True, text=True)


def read_pfm(path):
    """A colour PFM read independently of shadelab: header "PF", size, scale < 0 (little
    endian), then float32 RGB rows, bottom row first."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        width, height = map(int, f.readline().split())
        assert float(f.readline()) < 0
        data = np.frombuffer(f.read(), dtype="<f4")
    return data.reshape(height, width, 3)[::-1]


def small_scene():
    scene = shadelab.builtin_scene("default")
    scene["render"].update(width=80, height=60, samples=2, exposure=1.3)
    return scene


class Render(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.dir.name, "scene.json")
        with open(self.path, "w") as f:
            json.dump(small_scene(), f)

    def tearDown(self):
        self.dir.cleanup()

    def assert_equals_cli_pfm(self, backend):
        pfm = os.path.join(self.dir.name, backend + ".pfm")
        r = run_cli("render", self.path, "--backend", backend, "-o", pfm)
        self.assertEqual(r.returncode, 0, r.stderr)
        image = shadelab.render(self.path, backend=backend)
        self.assertEqual(image.dtype, np.float32)
        self.assertEqual(image.shape, (60, 80, 4))
        # Bit for bit: the same renderer, the same exposure applied in the same float.
        np.testing.assert_array_equal(image[..., :3], read_pfm(pfm))
        self.assertTrue(np.all((image[..., 3] >= 0) & (image[..., 3] <= 1)))

    def test_cpu_render_equals_the_command_lines_pfm_bit_for_bit(self):
        self.assert_equals_cli_pfm("cpu")

    def test_gl_render_equals_the_command_lines_pfm_bit_for_bit(self):
        self.assert_equals_cli_pfm("gl")

    def test_a_dict_a_json_string_and_a_path_are_the_same_scene(self):
        a = shadelab.render(small_scene(), backend="cpu")
        b = shadelab.render(json.dumps(small_scene()), backend="cpu")
        c = shadelab.render(self.path, backend="cpu")
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)

    def test_overrides_set_values_by_json_path(self):
        image = shadelab.render(self.path, backend="cpu", overrides={"render.width": 40, "render.height": 30})
        self.assertEqual(image.shape, (30, 40, 4))
        scene = small_scene()
        scene["render"].update(width=40, height=30)
        np.testing.assert_array_equal(image, shadelab.render(scene, backend="cpu"))
        self.assertEqual(shadelab.triangle_count(scene), 2 * 24 * 11 + 12)  # 12 x 24 UV sphere, cube

    def test_transparent_background_leaves_alpha_zero_and_colour_zero(self):
        scene = small_scene()
        scene["render"]["background"] = "none"
        image = shadelab.render(scene, backend="cpu")
        empty = image[..., 3] == 0
        self.assertGreater(empty.mean(), 0.3)
        self.assertTrue(np.all(image[empty][:, :3] == 0))

    def test_the_gil_is_released_while_rendering(self):
        # Another thread counts while a render runs. Holding the GIL, the render would let it
        # run at most one switch interval (5 ms); released, for most of the render.
        scene = small_scene()
        scene["render"].update(width=640, height=480, samples=8, shading="exact")  # ~0.2 s ray casting
        prepared = shadelab._scene(scene)  # so that the timed call is the C++ render alone
        renderer = shadelab.Renderer()._renderer
        counted = [0]
        stop = threading.Event()

        def count():
            while not stop.is_set():
                counted[0] += 1

        counter = threading.Thread(target=count)
        counter.start()
        try:
            before, start = counted[0], time.monotonic()
            time.sleep(0.2)  # the counting rate, with the GIL free
            rate = (counted[0] - before) / (time.monotonic() - start)
            before, start = counted[0], time.monotonic()
            renderer.render(prepared, "cpu", 1, "auto")
            seconds = time.monotonic() - start
            during = counted[0] - before
        finally:
            stop.set()
            counter.join()
        self.assertGreater(seconds, 0.05, "the render is too short to tell")
        self.assertGreater(during, 0.25 * rate * seconds,
                           f"{during} counts in {seconds:.3f} s of rendering, {rate:.0f} counts/s otherwise")


class Errors(unittest.TestCase):
    BAD = {"objects": [{"mesh": {"primitive": "uv-sphere", "radius": -1}}]}

    def test_a_bad_scene_raises_with_the_command_lines_message_and_the_json_path(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bad.json")
            with open(path, "w") as f:
                json.dump(self.BAD, f)
            cli = run_cli("render", path, "-o", os.path.join(d, "o.png"))
            self.assertEqual(cli.returncode, 3)
            with self.assertRaises(shadelab.BadInputError) as raised:
                shadelab.render(path, backend="cpu")
        e = raised.exception
        self.assertEqual("shadelab: " + str(e) + "\n", cli.stderr)
        self.assertEqual(e.json_path, "objects[0].mesh.radius")
        self.assertEqual(e.exit_code, 3)
        self.assertIsInstance(e, shadelab.Error)
        self.assertIsInstance(e, ValueError)

    def test_a_dict_names_no_file(self):
        with self.assertRaises(shadelab.BadInputError) as raised:
            shadelab.render(self.BAD, backend="cpu")
        self.assertEqual(str(raised.exception), "objects[0].mesh.radius: expected a number in [1e-06, 1e+06], got -1")

    def test_a_bad_override_names_its_path(self):
        with self.assertRaises(shadelab.BadInputError) as raised:
            shadelab.render(small_scene(), backend="cpu", overrides={"render.samples": 3})
        self.assertEqual(raised.exception.json_path, "render.samples")

    def test_usage_errors(self):
        with self.assertRaises(shadelab.UsageError) as raised:
            shadelab.render(small_scene(), backend="vulkan")
        self.assertEqual(raised.exception.exit_code, 2)
        self.assertIsNone(raised.exception.json_path)
        with self.assertRaises(shadelab.UsageError):
            shadelab.builtin_scene("teapot")
        with self.assertRaises(TypeError):
            shadelab.render(42)
        with self.assertRaises(shadelab.UsageError):
            shadelab.compare(np.zeros((4, 4, 4), np.float32), np.zeros((4, 5, 4), np.float32))

    def test_a_syntax_error_has_no_path(self):
        with self.assertRaises(shadelab.BadInputError) as raised:
            shadelab.render('{"render": {,}}')
        self.assertIn("1:13", str(raised.exception))
        self.assertIsNone(raised.exception.json_path)


class Compare(unittest.TestCase):
    def test_metrics_of_a_render_against_the_exact_sphere(self):
        scene = shadelab.builtin_scene("sphere")
        scene["render"].update(width=64, height=64)
        scene["objects"][0]["mesh"].update(stacks=6, slices=12)
        exact = shadelab.render(scene, overrides={"render.shading": "exact"})
        test = shadelab.render(scene, backend="cpu")
        m = shadelab.compare(exact, test)
        self.assertEqual(set(m), {"all", "interior", "silhouette"})
        keys = {"pixels", "rmse", "psnr", "max_error", "ssim", "peak_reference", "peak_test", "peak_error", "peak_shift"}
        self.assertEqual(set(m["all"]), keys)
        # PSNR from its definition on the sRGB-encoded values (IEC 61966-2-1), here in numpy.
        def srgb(v):
            v = np.clip(v.astype(np.float64), 0, 1)
            return np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
        mse = np.mean((srgb(test[..., :3]) - srgb(exact[..., :3])) ** 2)
        self.assertAlmostEqual(m["all"]["psnr"], 10 * np.log10(1 / mse), places=3)
        self.assertEqual(m["all"]["pixels"], 64 * 64)
        same = shadelab.compare(exact, exact)
        self.assertEqual(same["all"]["psnr"], float("inf"))
        self.assertEqual(same["interior"]["ssim"], 1.0)
        # Three channels: alpha 1.
        self.assertEqual(shadelab.compare(exact[..., :3], exact[..., :3])["all"]["psnr"], float("inf"))

    def test_save_writes_what_the_command_writes(self):
        scene = small_scene()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "s.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            self.assertEqual(run_cli("render", path, "--backend", "cpu", "-o", os.path.join(d, "cli.pfm")).returncode, 0)
            shadelab.save(os.path.join(d, "py.pfm"), shadelab.render(scene, backend="cpu"), scene)
            np.testing.assert_array_equal(read_pfm(os.path.join(d, "py.pfm")), read_pfm(os.path.join(d, "cli.pfm")))
            with self.assertRaises(shadelab.UsageError):
                shadelab.save(os.path.join(d, "x.bmp"), np.zeros((2, 2, 4), np.float32))


if __name__ == "__main__":
    unittest.main()
