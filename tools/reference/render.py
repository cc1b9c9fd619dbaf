#!/usr/bin/env python3
"""Ground truth for birsm: renders a scene exported by `birsm export-mitsuba` with Mitsuba 3's
path tracer, direct light only (max_depth 2) and direct + B bounces (max_depth 2 + B; one
bounce by default), with the same seed and sample count so that their difference is exactly
the indirect light of B bounces, for two seeds, and writes half-float EXRs and the references'
own noise.

    python render.py SCENE_DIR OUT_DIR [--spp 1024] [--variant scalar_rgb] [--bounces B]

Writes OUT_DIR/{direct,full,indirect}.exr (seed 0) and OUT_DIR/reference.json with the noise:
relative RMSE between the seed-0 and seed-1 renders / sqrt(2), over the image mean.
"""
import argparse, json, os, time
import mitsuba as mi
import numpy as np


def render(scene_xml, depth, spp, seed):
    scene = mi.load_file(scene_xml, max_depth=depth, spp=spp, seed=seed)
    return np.array(mi.render(scene, seed=seed, spp=spp))[..., :3].astype(np.float64)


def noise(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(2.0) / max(np.mean(np.abs(b)), 1e-30))


def write_half(path, img):
    bitmap = mi.Bitmap(img.astype(np.float32), pixel_format=mi.Bitmap.PixelFormat.RGB)
    bitmap.convert(component_format=mi.Struct.Type.Float16).write(path)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene_dir")
    p.add_argument("out_dir")
    p.add_argument("--spp", type=int, default=1024)
    p.add_argument("--variant", default="scalar_rgb")
    p.add_argument("--bounces", type=int, default=1, help="bounces of indirect light B (max_depth 2 + B)")
    a = p.parse_args()
    if not 1 <= a.bounces <= 16:
        p.error(f"--bounces {a.bounces} is not in 1..=16")
    depth = 2 + a.bounces
    mi.set_variant(a.variant)
    xml = os.path.join(a.scene_dir, "scene.xml")
    os.makedirs(a.out_dir, exist_ok=True)
    start = time.time()
    imgs = {(d, s): render(xml, d, a.spp, s) for d in (2, depth) for s in (0, 1)}
    direct, full = imgs[(2, 0)], imgs[(depth, 0)]
    indirect = full - direct
    write_half(os.path.join(a.out_dir, "direct.exr"), direct)
    write_half(os.path.join(a.out_dir, "full.exr"), full)
    write_half(os.path.join(a.out_dir, "indirect.exr"), indirect)
    info = {
        "renderer": f"mitsuba {mi.__version__} {a.variant}, path integrator, multijitter sampler, box filter",
        "spp": a.spp,
        "bounces": a.bounces,
        "max_depth": depth,
        "width": int(direct.shape[1]),
        "height": int(direct.shape[0]),
        "noise": {
            "direct": noise(imgs[(2, 0)], imgs[(2, 1)]),
            "full": noise(imgs[(depth, 0)], imgs[(depth, 1)]),
            "indirect": noise(imgs[(depth, 0)] - imgs[(2, 0)], imgs[(depth, 1)] - imgs[(2, 1)]),
        },
        "seconds": round(time.time() - start, 1),
    }
    with open(os.path.join(a.out_dir, "reference.json"), "w") as f:
        json.dump(info, f, indent=2)
    print(json.dumps(info))


if __name__ == "__main__":
    main()
