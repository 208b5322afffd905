"""The Kresling module on shells: sections, the specimen, the scene, the linear and the
nonlinear bend and the snap."""
