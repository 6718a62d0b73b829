gl_Position = MCDCMatrix * mlvVertexMC;
