"""The defect catalogues: deliberate bugs the checks must reject, each a :class:`Mutation`
(mutation) applied to a copy of a source folder — the shared loader's (loader) and the Vulkan
engine's shaders, at the kernel level (vpt_shaders) and the image level (vpt_images, vpt_lights).
Oracle data: no renderer imports it."""
