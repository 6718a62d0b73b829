mlvColourVSOutput = mlvColourMC;
