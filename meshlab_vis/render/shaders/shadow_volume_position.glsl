gl_Position = MCDCMatrix * vec4(vertexMC.xyz, mlvW);  // w = 0: a point at infinity
