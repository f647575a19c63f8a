import bpy

walker = bpy.context.scene.walker

walker.speed_mps = 1.2
walker.step_length_scale = 1.0
walker.step_height_m = 0.08
walker.arm_swing_scale = 1.0
walker.torso_lean_deg = 2.0
