import bpy

walker = bpy.context.scene.walker

walker.speed_mps = 0.7
walker.step_length_scale = 0.8
walker.step_height_m = 0.06
walker.arm_swing_scale = 0.6
walker.torso_lean_deg = 1.0
