import bpy

walker = bpy.context.scene.walker

walker.height_m = 1.4
walker.mass_kg = 40.0
walker.speed_mps = 1.1
walker.step_length_scale = 1.0
walker.step_height_m = 0.07
walker.arm_swing_scale = 1.2
walker.torso_lean_deg = 1.0
