"""The bpy-free core of Sampling Lab: numpy, scipy, colour-science and OpenEXR only."""
