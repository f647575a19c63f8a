import bpy

walker = bpy.context.scene.walker

walker.speed_mps = 0.8
walker.step_length_scale = 0.85
walker.step_height_m = 0.04
walker.arm_swing_scale = 0.3
walker.torso_lean_deg = 9.0
