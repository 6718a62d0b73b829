//VTK::System::Dec
// Gathers of 2 x 2 texels (box PCF kernels); the lookup uses them where this is defined.
#extension GL_ARB_texture_gather : enable
