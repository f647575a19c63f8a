import bpy

walker = bpy.context.scene.walker

walker.speed_mps = 1.5
walker.step_length_scale = 1.0
walker.step_height_m = 0.1
walker.arm_swing_scale = 1.4
walker.torso_lean_deg = 5.0
