"""Template CFD meshes around NACA 0012 (paper Sec. III.D and IV.B)."""

from aero_opt.mesh.templates.registry import build_template, describe_templates, register_template, template_names

__all__ = ["build_template", "describe_templates", "register_template", "template_names"]
