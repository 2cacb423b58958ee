#!/usr/bin/env python3
"""Frame time with the deep-sky objects on against off, in the same process and the same rounds.

One StarRenderer over the Hipparcos sky at 1280×720; per view, frames alternate between the renderer
with the :class:`~spacesim.render.deepsky.DeepSkyLayer` attached and without it (detached from the
renderer's footprint passes), each timed to ``ctx.finish()``; the medians and their ratio are printed.
The camera is still (the layer re-computes its quads only when the camera moves or the exposure
changes), as in the galaxy's benchmark.

``--compare-fuse`` interleaves a frame of a layer whose largest glow is drawn into the HDR buffer and
tone-mapped as the others are (``DeepSkyLayer.fuse`` off) and prints its median and ratio: what fusing its light
into its tone map saves. ``--reduction N`` draws the large glows at 1/N of the resolution and adds them
upsampled (the layer's default, 1: all at full resolution); ``--compare-reduction`` interleaves a third frame,
the layer at full resolution, and prints its median too (with ``--reduction 3``: does the reduction pay?).
``--passes`` also times the layer's two passes on their own, each between ``ctx.finish()`` calls (its light into the HDR
buffer, its footprint tone map), over the same rounds. ``--moving`` moves the camera 0.001 pc every round
(the layer re-makes its quads every frame, as in a flight). ``--cpu`` also prints the process's CPU time per
frame (the Python thread and llvmpipe's rasterizer threads together), on and off: on a shared machine it
moves far less with the other processes' load than the wall time does. ``--split`` interleaves two more
frames, each a layer doing half its work — its light without its footprint tone map, and its footprint tone
map over a buffer it added no glow light to (both images wrong, for timing only) — and prints what each adds
to the frame without the deep sky (wall and CPU ms): the two halves of the layer's cost in the frame (its
largest glow drawn into the HDR buffer in both, not fused into its tone map).
``--galaxy`` adds the Milky Way's layer (its diffuse light and procedural stars, one still map, as ``shot``
makes it) to the renderer in every frame, with and without the deep sky, as ``fly``'s default draws them;
``--compare-tone`` (with ``--galaxy``) interleaves one more frame, the deep sky on and tone-mapped by the exact
full-screen pass (the renderer's ``footprint_sky_share`` below 0), against the renderer's own choice (the
diffuse light's fast tone map with the footprints' exact tone map over it while the glows' ellipses cover at
most that share of the image), and prints its median, its ratio to the frame without the deep sky, and the
glows' share of the image. ``--share S`` sets that share (10: the fast tone map whatever the glows cover);
``--standoff KPC`` (repeatable) adds the view of M31 at 60° from that far short of it (the break-even's sweep).
``--compare-map`` (with ``--galaxy``) interleaves a frame of a layer that draws no glow into the Milky Way's diffuse
map (``DeepSkyLayer.into_map`` off: every glow at full resolution, tone-mapped over its quad) and prints its median
and ratio: what drawing the large glows into the map saves. ``--compare-apart`` (with ``--galaxy``) interleaves a
frame of a layer whose disc's middle over the map is drawn over its quad reading the HDR buffer everywhere and
whose glows apart from the others are drawn and tone-mapped in two passes (``fused_polygon``, ``fused_split``,
``fuse_apart`` off) and prints its median and ratio: what those three save.
``--compare-quad`` interleaves a frame of a layer whose fused glow is drawn over its whole quad
(``DeepSkyLayer.fused_polygon`` off) and prints its median and ratio: what the polygon saves; ``--compare-split``
one whose fused glow reads the HDR buffer over all its pixels (``DeepSkyLayer.fused_split`` off: what reading it
only under the other glows saves where no star is drawn). ``--fused-shapes``
then times the fused glow's pass alone (over the stars alone), drawn ten times between two ``ctx.finish()`` calls,
over its whole quad and over polygons of 6 to 16 sides round its dark reach (CPU ms a draw, the shapes
interleaved): what the corners cost, and the polygons' shared edges.

Run: ``python benchmarks/deepsky_frame.py [--rounds 30] [--size 1280x720] [--reduction N] [--compare-reduction]
[--compare-fuse] [--passes] [--moving] [--cpu] [--split] [--galaxy [--compare-tone] [--compare-map]
[--compare-apart] [--share S]]
[--standoff KPC]
[--view M31] [--compare-quad] [--compare-split] [--fused-shapes]``
"""
from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable
from typing import Any


def _versus(label: str, variant: str, times: dict[str, list[float]], cpu: dict[str, list[float]]) -> str:
    """A variant's median frame, wall and CPU (ms), each with its ratio to the frame without the deep sky."""
    t, c = statistics.median(times[variant]), statistics.median(cpu[variant])
    return (f"  {label} {t:7.2f} (ratio {t / statistics.median(times['off']):5.3f}, cpu {c:6.2f} ratio "
            f"{c / statistics.median(cpu['off']):5.3f})")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--reduction", type=int, default=None, help="the layer's reduction (default: its own)")
    ap.add_argument("--compare-reduction", action="store_true", help="also time the layer at full resolution")
    ap.add_argument("--compare-fuse", action="store_true",
                    help="also time the layer with its largest glow drawn into the HDR buffer as the others")
    ap.add_argument("--passes", action="store_true", help="also time the layer's light and tone passes alone")
    ap.add_argument("--moving", action="store_true", help="move the camera a little every round")
    ap.add_argument("--cpu", action="store_true", help="also print the process's CPU ms per frame")
    ap.add_argument("--split", action="store_true", help="also time the layer's light alone and its tone alone")
    ap.add_argument("--galaxy", action="store_true", help="the Milky Way's layer on in every frame")
    ap.add_argument("--compare-tone", action="store_true",
                    help="also time the deep sky's frame through the exact full-screen tone map")
    ap.add_argument("--compare-map", action="store_true",
                    help="also time the layer with no glow drawn into the Milky Way's diffuse map")
    ap.add_argument("--compare-apart", action="store_true",
                    help="also time the layer with its middle over its quad and no glow fused apart")
    ap.add_argument("--share", type=float, default=None, help="the renderer's footprint_sky_share")
    ap.add_argument("--standoff", type=float, action="append", default=[],
                    help="also M31 at 60° from this many kpc short of it (repeatable)")
    ap.add_argument("--view", action="append", default=None,
                    help="only the views whose name contains this (repeatable; default: all)")
    ap.add_argument("--compare-quad", action="store_true",
                    help="also time the layer with its fused glow drawn over its whole quad")
    ap.add_argument("--compare-split", action="store_true",
                    help="also time the layer with its fused glow reading the HDR buffer over all its pixels")
    ap.add_argument("--fused-shapes", action="store_true",
                    help="also time the fused glow's pass alone over its quad and over polygons")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))

    import numpy as np

    from spacesim.core.vocabulary import RenderSettings
    from spacesim.gpu.context import create_context
    from spacesim.render.deepsky import FULL, FUSED, LOW, DeepSkyLayer
    from spacesim.render.galaxy import GalaxyLayer, GalaxyOptions
    from spacesim.render.starfield import StarRenderer
    from spacesim.seed.camera import camera_for, look_orientation
    from spacesim.sky.stars import load_hipparcos_field

    ctx = create_context()
    field = load_hipparcos_field()
    views = {"Orion, 60°": (83.8, -5.4, 60.0, 0.0), "M31, 6°": (10.68, 41.27, 6.0, 0.0),
             "Virgo cluster, 20°": (187.0, 12.5, 20.0, 0.0),
             # where G stops at M31 (its disc fills 80 % of the view): 45.5 kpc short of it
             "M31 from 45 kpc, 60°": (10.68, 41.27, 60.0, 45.5e3)}
    for kpc in a.standoff:
        views[f"M31 from {kpc:g} kpc, 60°"] = (10.68, 41.27, 60.0, 1e3 * kpc)
    if a.view:
        views = {k: v for k, v in views.items() if any(f.lower() in k.lower() for f in a.view)}
    print(f"{w}x{h}, {a.rounds} interleaved rounds, median ms (deep sky on / off)"
          + (", the Milky Way on in both" if a.galaxy else ""))
    for name, (ra, dec, fov, short) in views.items():
        r = StarRenderer(ctx, (w, h), RenderSettings(fov_deg=fov))
        r.set_stars(field)
        galaxy = GalaxyLayer(r, options=GalaxyOptions.still()) if a.galaxy else None
        layer = DeepSkyLayer(r)
        if a.reduction is not None:
            layer.reduction = a.reduction
        layers = {"on": layer}
        if a.compare_reduction:  # a second layer at full resolution, each keeping its own quads
            layers["full-res"] = DeepSkyLayer(r)
            layers["full-res"].reduction = 1
        if a.compare_fuse:  # the same quads, the largest glow's light drawn into the HDR buffer and tone-mapped after
            layers["unfused"] = DeepSkyLayer(r)
            layers["unfused"].fuse = False
        if a.compare_quad:  # the same quads, the fused glow over its whole quad instead of its polygon
            layers["quad"] = DeepSkyLayer(r)
            layers["quad"].fused_polygon = False
        if a.compare_split:  # the same quads, the fused glow reading the HDR buffer everywhere
            layers["one read"] = DeepSkyLayer(r)
            layers["one read"].fused_split = False
        if a.split:  # the light without the tone map; the tone map without the glows' light
            layers["light"] = DeepSkyLayer(r)
            layers["light"].tone = lambda _ctx, _guard, diffuse=False: None  # type: ignore[method-assign]
            layers["tone"] = DeepSkyLayer(r)
            for which in (FULL, LOW):
                layers["tone"]._quads[which].render = lambda _name: None  # type: ignore[method-assign]
            for half in ("light", "tone"):  # every glow in both halves (none fused into its tone map)
                layers[half].fuse = False
        if a.compare_map:  # the same glows, none into the diffuse map
            layers["no map"] = DeepSkyLayer(r)
            layers["no map"].into_map = False
        if a.compare_apart:  # the same glows, the middle over its quad read everywhere, none fused apart
            layers["two-pass"] = DeepSkyLayer(r)
            layers["two-pass"].fused_polygon = layers["two-pass"].fused_split = layers["two-pass"].fuse_apart = False
        if a.compare_tone:  # the same layer, the frame tone-mapped by the exact full-screen pass
            layers["exact tone"] = layer
        r.footprint_passes.clear()
        share = r.footprint_sky_share if a.share is None else a.share
        tex = ctx.texture((w, h), 4)
        fbo = ctx.framebuffer(color_attachments=[tex])
        u = np.array([math.cos(math.radians(dec)) * math.cos(math.radians(ra)),
                      math.cos(math.radians(dec)) * math.sin(math.radians(ra)), math.sin(math.radians(dec))])
        where = (0.0, 0.0, 0.0) if not short else tuple(u * (783.4e3 - short))  # M31 at McConnachie's 783.4 kpc
        cam = camera_for("quaternion", where, look_orientation(ra, dec))
        variants = ("on", "off", *(v for v in ("full-res", "unfused", "quad", "one read", "light", "tone",
                                                   "no map", "two-pass", "exact tone")
                                     if v in layers))
        passes: dict[str, list[float]] = {"light": [], "tone": []}
        if a.passes:
            for key, method in (("light", "add_light"), ("tone", "tone")):
                setattr(layer, method, _timed(ctx, getattr(layer, method), passes[key]))
        times: dict[str, list[float]] = {v: [] for v in variants}
        cpu: dict[str, list[float]] = {v: [] for v in variants}
        for k in range(a.rounds + 3):
            if a.moving:
                cam = camera_for("quaternion", tuple(np.asarray(where) + 1e-3 * k), look_orientation(ra, dec))
            for v in variants:
                r.footprint_passes[:] = [layers[v]] if v in layers else []
                r.footprint_sky_share = -1.0 if v == "exact tone" else share
                c0, t0 = time.process_time(), time.perf_counter()
                r.render(cam, fbo)
                ctx.finish()
                if k >= 3:  # warm-up rounds not counted
                    times[v].append(1e3 * (time.perf_counter() - t0))
                    cpu[v].append(1e3 * (time.process_time() - c0))
        on_ms, off_ms = statistics.median(times["on"]), statistics.median(times["off"])
        r.footprint_passes[:] = [layer]
        r.footprint_sky_share = share
        r.render(cam, fbo)
        extra = ""
        if a.compare_tone:
            extra += (_versus("exact-tone on", "exact tone", times, cpu)
                      + f"; glows {layer.footprint_px() / (w * h):5.3f} of the image")
        if a.passes:  # the rounds' samples: warm-up rounds dropped
            light, tone = (statistics.median(passes[k][3:]) for k in ("light", "tone"))
            extra += f"  light pass {light:6.2f}  tone pass {tone:6.2f}"
        if a.compare_reduction:
            full = statistics.median(times["full-res"])
            extra = f"  full-res {full:7.2f} (ratio {full / off_ms:5.3f})"
        if a.compare_fuse:
            extra += _versus("unfused", "unfused", times, cpu)
        if a.compare_quad:
            extra += _versus("quad", "quad", times, cpu)
        if a.compare_split:
            extra += _versus("one read", "one read", times, cpu)
        if a.compare_map:
            extra += _versus("no map", "no map", times, cpu)
        if a.compare_apart:
            extra += _versus("two-pass", "two-pass", times, cpu)
        if a.cpu:
            c_on, c_off = statistics.median(cpu["on"]), statistics.median(cpu["off"])
            extra += f"  cpu on {c_on:6.2f} off {c_off:6.2f} ratio {c_on / c_off:5.3f}"
        if a.split:
            c_off = statistics.median(cpu["off"])
            for v in ("light", "tone"):
                extra += (f"  {v} alone +{statistics.median(times[v]) - off_ms:5.2f}"
                          f" (cpu +{statistics.median(cpu[v]) - c_off:5.2f})")
        print(f"{name:20s} on {on_ms:7.2f}  off {off_ms:7.2f}  ratio {on_ms / off_ms:5.3f}{extra}  "
              f"(glows drawn {layer.drawn}, {layer.drawn_low} reduced, {layer.drawn_in_map} in the map; "
              f"tone {r.last_tone})")
        if a.fused_shapes and layer._quads[FUSED].count:
            print(" " * 21 + "the fused pass alone, CPU ms a draw: " + _fused_shapes(ctx, r, layer, fbo))
        fbo.release()
        tex.release()
        for lay in {id(v): v for v in layers.values()}.values():
            lay.release()
        if galaxy is not None:
            galaxy.release()
        r.release()
    return 0


def _fused_shapes(ctx: Any, r: Any, layer: Any, fbo: Any, rounds: int = 13, reps: int = 10) -> str:
    """The layer's fused glow (its last frame's) drawn alone into ``fbo`` as its tone map draws it, over its quad and
    over polygons round its dark reach, ``reps`` draws between two ``ctx.finish()``: the median CPU ms a draw."""
    import moderngl

    from spacesim.core.resources import read_text
    from spacesim.render import deepsky as rd

    q = layer._quads[rd.FUSED]
    kind = q.runs[0][0]
    vert = read_text("shaders", "deepsky.vert")
    frag = rd.fused_source(kind)
    view = layer._frame_view()
    shapes: dict[str, tuple[Any, int]] = {}
    for name, v, n in [("quad", vert, 6)] + [(f"{k}-gon", rd.polygon_source(vert, k), 3 * (k - 2))
                                             for k in (6, 8, 12, 16)]:
        prog = ctx.program(vertex_shader=v, fragment_shader=frag)
        prog["hdr"].value = 0
        prog["guard"].value = r._guard
        prog["tan_half"].value = view[0]
        prog["rot"].write(view[1])
        if "reach" in prog:
            prog["reach"].value = q.reach
        shapes[name] = (ctx.vertex_array(prog, [(q.buf, rd._FORMAT, *rd._ATTRS)], skip_errors=True), n)
    w, h = r.size
    g = r._guard
    fbo.use()
    fbo.viewport = (-g, -g, w + 2 * g, h + 2 * g)
    ctx.disable(moderngl.BLEND)
    r._hdr_tex.use(0)
    got: dict[str, list[float]] = {k: [] for k in shapes}
    for k in range(rounds):
        for name, (vao, n) in shapes.items():
            ctx.finish()
            c0 = time.process_time()
            for _ in range(reps):
                vao.render(moderngl.TRIANGLES, vertices=n, instances=1)
            ctx.finish()
            if k >= 2:
                got[name].append(1e3 * (time.process_time() - c0) / reps)
    fbo.viewport = (0, 0, w, h)
    for vao, _n in shapes.values():
        vao.program.release()
        vao.release()
    return ", ".join(f"{k} {statistics.median(v):.3f}" for k, v in got.items()) + f" (reach {q.reach:.3f})"


def _timed(ctx: object, fn: Callable[..., Any], out: list[float]) -> Callable[..., Any]:
    """``fn`` timed from a finished pipeline to a finished pipeline, each call's ms appended to ``out``."""
    def run(*args: Any, **kw: Any) -> Any:
        ctx.finish()  # type: ignore[attr-defined]
        t0 = time.perf_counter()
        result = fn(*args, **kw)
        ctx.finish()  # type: ignore[attr-defined]
        out.append(1e3 * (time.perf_counter() - t0))
        return result
    return run


if __name__ == "__main__":
    raise SystemExit(main())
