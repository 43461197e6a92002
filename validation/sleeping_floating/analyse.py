#!/usr/bin/env python3
"""Analysis of the floating sleeping study (validation/sleeping_floating):
validation/sleeping/analyse.py with this study's scene.

Usage: analyse.py SWEEP_DIR OUT_DIR [WALL_SECONDS]
"""
import importlib.util
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location(
    "sleeping_analyse", os.path.join(here, "..", "sleeping", "analyse.py"))
sleeping = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sleeping)

STUDY = {
    "folder": "sleeping_floating",
    "scene": "scenes/rubble_push_floating.toml",
    "what": "the blocks of scenes/rubble_push.toml afloat: three rows of 1 m x 0.4 m ice blocks"
            " (%d blocks, %d triangles, friction 0.3) in water 1.2 m deep above the floor,"
            " floating as one accumulation after a settling of 6 s, pushed 1 m by a wall at"
            " 0.5 m/s.",
    "floor": False,
}

if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    sleeping.main(sys.argv[1], sys.argv[2], sleeping.num(sys.argv[3]) if len(sys.argv) > 3 else 0,
                  study=STUDY)
