// (VTK::TCoord::Impl dropped on purpose: the material samples its own textures, and VTK
// must not multiply them into the colour after lighting.)
