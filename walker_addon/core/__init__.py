"""The walker's core: physics, gait, IK and planning. numpy + mujoco only; never imports bpy."""
