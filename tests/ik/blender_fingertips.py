# Imports a BVH file into Blender (headless) and prints the world position of every bone's tail
# at the given BVH frames, one line each: "TIP <bone> <frame> <x> <y> <z>", in the BVH's own
# axes (Y up) and units. Run: blender -b --factory-startup --python-exit-code 1 -P this.py -- FILE.bvh F1 F2 ...
import builtins
import sys

import bpy

# Blender 3.4's BVH importer opens its file with mode 'rU', which Python 3.11 removed.
_open = builtins.open


def _open_without_U(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_U

args = sys.argv[sys.argv.index("--") + 1:]
path, frames = args[0], [int(f) for f in args[1:]]
bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, frame_start=1, rotate_mode="NATIVE",
                        axis_forward="-Z", axis_up="Y", update_scene_duration=True)
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
for frame in frames:
    bpy.context.scene.frame_set(frame + 1)  # BVH frame 0 is Blender frame 1 (frame_start)
    for bone in armature.pose.bones:
        t = armature.matrix_world @ bone.tail
        # Blender's Z up back to the BVH's Y up: (x, y, z)_blender = (x, -z, y)_bvh.
        print("TIP %s %d %.6f %.6f %.6f" % (bone.name, frame, t.x, t.z, -t.y))
sys.stdout.flush()
