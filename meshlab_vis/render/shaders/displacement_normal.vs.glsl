normalVCVSOutput = normalMatrix * mlvNormalMC;
