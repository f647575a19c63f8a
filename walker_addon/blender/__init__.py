"""The Blender layer: settings, operators, panel. Imports bpy; the core never imports this package."""
