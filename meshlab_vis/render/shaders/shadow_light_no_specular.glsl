    sf = 0.0;  // the material has no specular term: VTK would multiply it by 0
