vertexVCVSOutput = MCVCMatrix * mlvVertexMC;
