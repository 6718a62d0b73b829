//VTK::Normal::Dec
// Homogeneous w of each shadow-volume vertex: 1 on the caster, 0 for the copy extruded
// to infinity (its xyz is then the direction away from the light).
in float mlvW;
