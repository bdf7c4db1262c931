"""Texel bakes at production size (issue 28 section 5): the demo's texel scene
(data/scenes/texels), shadowed, order 2, through `prt bake --texels NxN`, for two builds of prt
in one run (a base and a new one, interleaved, so that the machine's other work weighs on both
alike): the texels baked, the rays, the bake's own time (`bake_seconds` of the report: rasterising,
the unocclude pass, the bake, the gutter), the whole command's time (the EXR's writing included),
its CPU time, and its peak resident set (/usr/bin/time -v). Prints a Markdown table.

    python3 bench/texels_size.py BASE_BUILD NEW_BUILD [N:SAMPLES ...]
      (default sizes: 256:1024 2048:16 4096:16; each build folder holds bin/prt and lib/)
"""
import json
import os
import re
import subprocess
import sys
import tempfile

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def run(build, n, samples, out):
    env = dict(os.environ, LD_LIBRARY_PATH=os.path.join(build, "lib"))
    cmd = ["/usr/bin/time", "-v", os.path.join(build, "bin", "prt"), "bake", "--mesh",
           os.path.join(REPO, "data/scenes/texels/texels.obj"), "--env", os.path.join(REPO, "data/env/studio.exr"),
           "--type", "shadowed", "--samples", str(samples), "--texels", "%dx%d" % (n, n), "-o", out,
           "--report", os.path.join(out, "r.json")]
    log = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stderr
    r = json.load(open(os.path.join(out, "r.json")))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", log).group(1)) * 1024
    cpu = sum(float(re.search(p + r" \(seconds\): (\S+)", log).group(1)) for p in ("User time", "System time"))
    image = n * n * 4 * (27 + 1)  # the EXR's floats: R, G, B x 9 coefficients and coverage
    return r, cpu, rss, image


def main():
    base, new = sys.argv[1], sys.argv[2]
    sizes = [tuple(int(x) for x in a.split(":")) for a in sys.argv[3:]] or [(256, 1024), (2048, 16), (4096, 16)]
    print("| build | atlas | samples | texels baked | rays | bake (s) | command (s) | CPU (s) | peak RSS (GB) | RSS / float image |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for n, samples in sizes:
            for tag, build in (("base", base), ("new", new)):
                out = os.path.join(tmp, "%s_%d" % (tag, n))
                os.makedirs(out)
                r, cpu, rss, image = run(build, n, samples, out)
                print("| %s | %d² | %d | %d | %.0f M | %.2f | %.2f | %.1f | %.2f | %.2f |" % (
                    tag, n, samples, r["texels_baked"], r["rays"] / 1e6, r["bake_seconds"], r["seconds"], cpu,
                    rss / 1e9, rss / image), flush=True)
                os.remove(os.path.join(out, "transport_texels.exr"))


if __name__ == "__main__":
    main()
