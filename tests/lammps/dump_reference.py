#!/usr/bin/python3
"""Reference measurements of an exported shear-cell run, computed from its files alone.

    dump_reference.py DIR  ->  one JSON object on stdout

DIR holds what `segmix dem export --engine lammps` and a LAMMPS run of its deck leave: the case
segmix_case.toml, the frames dump.shear (id type radius x y z vx vy vz ix iy iz, in any order)
and the top-wall series series.txt ("# step t wall_y ..."). Written independently of segmix's
C++ (its own parsing, its own sphere-slab volume), to check `segmix compare --dem` against
(tests/lammps/test_dump_record.cpp). The definitions are docs/scale.md's:

  t_k = (step_k - step_0) dt,  dt = dem.collision_time / dem.timestep_fraction
  bins of width dem.bin_width (0: d_bar / 2) from y = 0, ceil(1.15 flow.height / width) of them;
  each sphere's volume split exactly between them: V(a, b) = pi [r^2 s - s^3/3] from s0 to s1,
  s the height above the centre clipped to [-r, r]
  h_k = wall_y of the series row at step_k
  yR_k = (sum y_b c_b / sum c_b - h/2) / (h/4) over bins with centre < h_k and volume > 0
  MSD_z,k = mean (dz - mean dz)^2, dz = z + iz w - (z + iz w) at frame 0
  D_z = half the least-squares slope of MSD_z(t) over [dem.fit_start, dem.fit_end]
  window j of W = max(sample, output) steps: frame 0 and the frames with 0 < s <= W in window 0,
  c_b = sum V_rising / sum V over the window's frames
  height = mean wall_y over the series rows from step_0 to the last frame's step,
  phi = mean V_grains / (l w wall_y) over those rows, rho_B = M_grains / (l w height)
"""
import json
import math
import sys
import tomllib
from pathlib import Path


def read_frames(path):
    lines = path.read_text().splitlines()
    k = 0
    frames = []
    while k < len(lines):
        if not lines[k].strip():
            k += 1
            continue
        assert lines[k].startswith("ITEM: TIMESTEP"), lines[k]
        step = int(lines[k + 1])
        n = int(lines[k + 3])
        box = [tuple(map(float, lines[k + 5 + i].split()[:2])) for i in range(3)]
        cols = lines[k + 8].split()[2:]
        rows = [dict(zip(cols, lines[k + 9 + i].split())) for i in range(n)]
        frames.append((step, box, rows))
        k += 9 + n
    return frames


def slab(r, yc, a, b):
    s0, s1 = max(a - yc, -r), min(b - yc, r)
    if s1 <= s0:
        return 0.0
    return math.pi * ((r * r * s1 - s1 ** 3 / 3) - (r * r * s0 - s0 ** 3 / 3))


def main():
    d = Path(sys.argv[1])
    case = tomllib.loads((d / "segmix_case.toml").read_text())
    mix, flow, dem, run = case["mixture"], case["flow"], case["dem"], case["run"]
    d_bar = 0.5 * (mix["d_S"] + mix["d_L"]) if mix["kind"] == "size" else mix["d"]
    rho = ({0: mix["rho"], 1: mix["rho"]} if mix["kind"] == "size"
           else {0: mix["rho_H"], 1: mix["rho_L"]})
    species = {}
    for item in dem["type_map"].split(","):
        types, sp = item.split("=")
        lo, _, hi = types.partition("-")
        for t in range(int(lo), int(hi or lo) + 1):
            species[t] = int(sp)
    dt = dem["collision_time"] / dem["timestep_fraction"]
    W = max(max(1, round(dem["sample_interval"] / dt)), max(1, round(run["output_interval"] / dt)))
    bw = dem["bin_width"] or 0.5 * d_bar
    nb = math.ceil(1.15 * flow["height"] / bw)

    series_lines = (d / "series.txt").read_text().splitlines()
    names = series_lines[0].lstrip("#").split()
    series = [dict(zip(names, map(float, l.split()))) for l in series_lines[1:] if l.strip()]
    wall_at = {int(row["step"]): row["wall_y"] for row in series}

    frames = read_frames(d / "dump.shear")
    step0 = frames[0][0]
    (xlo, xhi), _, (zlo, zhi) = frames[0][1]
    width, area = zhi - zlo, (xhi - xlo) * (zhi - zlo)
    z0 = {row["id"]: float(row["z"]) + int(row["iz"]) * width for row in frames[0][2]}
    out = {"t": [], "yR": [], "msd_z": [], "c": []}
    win, win_rise, win_vol = 0, [0.0] * nb, [0.0] * nb
    for step, _, rows in frames:
        s = step - step0
        h = wall_at[step]
        rise, vol = [0.0] * nb, [0.0] * nb
        dz = []
        for row in rows:
            r, y = float(row["radius"]), float(row["y"])
            sp = species[int(row["type"])]
            for b in range(nb):
                v = slab(r, y, b * bw, (b + 1) * bw)
                vol[b] += v
                if sp == 1:
                    rise[b] += v
            dz.append(float(row["z"]) + int(row["iz"]) * width - z0[row["id"]])
        m0 = m1 = 0.0
        for b in range(nb):
            yc = (b + 0.5) * bw
            if yc < h and vol[b] > 0:
                m0 += rise[b] / vol[b]
                m1 += yc * rise[b] / vol[b]
        mean_dz = sum(dz) / len(dz)
        out["t"].append(s * dt)
        out["yR"].append((m1 / m0 - h / 2) / (h / 4))
        out["msd_z"].append(sum((x - mean_dz) ** 2 for x in dz) / len(dz))
        j = 0 if s == 0 else (s - 1) // W
        if j != win:
            out["c"].append([a / v if v > 0 else None for a, v in zip(win_rise, win_vol)])
            win, win_rise, win_vol = j, [0.0] * nb, [0.0] * nb
        win_rise = [a + b for a, b in zip(win_rise, rise)]
        win_vol = [a + b for a, b in zip(win_vol, vol)]
    out["c"].append([a / v if v > 0 else None for a, v in zip(win_rise, win_vol)])

    ts = [(t, m) for t, m in zip(out["t"], out["msd_z"])
          if dem["fit_start"] - 1e-12 <= t <= dem["fit_end"] + 1e-12]
    n = len(ts)
    st, sm = sum(t for t, _ in ts), sum(m for _, m in ts)
    stt, stm = sum(t * t for t, _ in ts), sum(t * m for t, m in ts)
    out["D_z"] = 0.5 * (n * stm - st * sm) / (n * stt - st * st)
    out["C_D"] = out["D_z"] / (flow["shear_rate"] * d_bar ** 2)

    grains = frames[0][2]
    volume = sum(4 / 3 * math.pi * float(g["radius"]) ** 3 for g in grains)
    mass = sum(rho[species[int(g["type"])]] * 4 / 3 * math.pi * float(g["radius"]) ** 3
               for g in grains)
    heights = [row["wall_y"] for row in series if step0 <= row["step"] <= frames[-1][0]]
    out["height"] = sum(heights) / len(heights)
    out["phi"] = sum(volume / (area * h) for h in heights) / len(heights)
    out["rho_B"] = mass / (area * out["height"])
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
