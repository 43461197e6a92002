#!/usr/bin/env python3
"""Where the time of a 2D FEM-DEM step goes, from a `perf record` profile.

The narrow-phase kernel (contact::contact_tri_tri) is inlined into
Model2D::compute_forces, so a per-symbol report cannot separate it from the
rest of the force pass. This script resolves every sample's address with
`addr2line -i` (inline chain, needs a build with -g) and sorts it into the
phases of docs/developer/benchmarks.md ("Where a step's time goes"):

  element pass      fem::cst_internal_forces
  broad phase       contact::BroadPhase2D (build and needs_rebuild)
  narrow phase      the pair loop of compute_forces: the inlined
                    contact_tri_tri and its out-of-line helpers (kernel), and
                    the loop's own lines (gather, scatter)
  rest of forces    the other lines of compute_forces (zeroing f, forces on
                    prescribed bodies, gravity)
  update            Model2D::step (kinetic energy, leapfrog update)
  outside the step  set-up (mesh, model construction), loader, kernel

Usage (docs/developer/benchmarks.md):
  perf record -e cpu-clock -F 999 -o perf.data \
      ./build/prof/apps/rubble_reference2d b --side 25
  python3 scripts/perf_breakdown.py perf.data build/prof/apps/rubble_reference2d \
      src/rubble/solve/model2d.cpp
"""
import collections
import re
import subprocess
import sys


def pair_loop_lines(source):
    """Line range of compute_forces' contact block: from `if (_contact_pass) {`
    inside compute_forces to the comment that follows the block."""
    lines = open(source).read().splitlines()
    start = next(i for i, l in enumerate(lines) if "void Model2D::compute_forces()" in l)
    first = next(i for i in range(start, len(lines)) if "if (_contact_pass) {" in lines[i])
    last = next(i for i in range(first, len(lines)) if "Forces on prescribed bodies" in lines[i])
    return first + 1, last + 1  # 1-based, [first, last)


def main():
    data, binary, source = sys.argv[1:4]
    lo, hi = pair_loop_lines(source)
    symbols = {}
    # Mangled names on both sides: overloads (two cst_internal_forces) stay apart.
    for line in subprocess.run(["nm", binary], capture_output=True, text=True).stdout.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3 and parts[0] and parts[1] in "tTwW":
            symbols.setdefault(parts[2], int(parts[0], 16))
    script = subprocess.run(["perf", "script", "--no-demangle", "-i", data, "-F", "ip,sym,symoff,dso"],
                            capture_output=True, text=True).stdout
    counts = collections.Counter()
    total = 0
    pending = collections.Counter()  # (symbol, address) -> samples in our binary
    for line in script.splitlines():
        m = re.match(r"\s*[0-9a-f]+ (\S+)\+0x([0-9a-f]+) \((.*)\)", line)
        if not m:
            continue
        total += 1
        sym, off, dso = m.group(1), int(m.group(2), 16), m.group(3)
        if not dso.endswith(binary.split("/")[-1]) or sym not in symbols:
            counts["outside the step"] += 1
            continue
        pending[(sym, symbols[sym] + off)] += 1
    addrs = sorted({a for _, a in pending})
    chains = {}
    if addrs:
        out = subprocess.run(["addr2line", "-e", binary, "-f", "-i", "-C", "-a"] + [hex(a) for a in addrs],
                             capture_output=True, text=True).stdout.splitlines()
        cur = None
        for l in out:
            if l.startswith("0x"):
                cur = int(l, 16)
                chains[cur] = []
            else:
                chains[cur].append(l)
    names = sorted({s for s, _ in pending})
    demangled = dict(zip(names, subprocess.run(["c++filt"], input="\n".join(names), capture_output=True,
                                               text=True).stdout.splitlines()))
    for (mangled, addr), n in pending.items():
        sym = demangled.get(mangled, mangled)
        chain = chains.get(addr, [])
        files = chain[1::2]  # innermost first, outermost last
        funcs = chain[0::2]
        if "cst_internal_forces" in sym:
            phase = "element pass"
        elif "BroadPhase2D" in sym:
            name = sym.split("(")[0].split("::")[-1]
            phase = "broad phase (needs_rebuild)" if name == "needs_rebuild" else "broad phase (build)"
        elif "rubble::contact::" in sym:
            phase = "narrow phase: kernel"
        elif "compute_forces" in sym:
            outer = files[-1] if files else ""
            mline = re.search(r"model2d\.cpp:(\d+)", outer)
            if any("potential2d.h" in f for f in files) or any("rubble::contact::" in f for f in funcs):
                phase = "narrow phase: kernel"
            elif mline and lo <= int(mline.group(1)) < hi:
                phase = "narrow phase: gather, scatter"
            else:
                phase = "rest of forces"
        elif "Model2D::step" in sym:
            phase = "update"
        else:
            phase = "outside the step"
        counts[phase] += n
    step = total - counts["outside the step"]
    print(f"{total} samples, {step} in the step (pair loop: model2d.cpp lines {lo}-{hi - 1})")
    for phase, n in counts.most_common():
        share = f"{100.0 * n / step:5.1f} % of the step" if phase != "outside the step" else ""
        print(f"  {phase:32s} {n:7d}  {share}")


if __name__ == "__main__":
    main()
