# hdOiio: the image codec plugin (OpenImageIO). Nothing else links OpenImageIO: its ~250
# libraries load only when the first image is decoded, read or written.
hdgltf_add_plugin(NAME hdOiio SOURCES oiioImageCodec.cpp oiioCanvas.cpp pluginEntry.cpp
  LINK hdgltf::schema PkgConfig::OIIO)
