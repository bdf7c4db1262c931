// The file formats prt reads and writes besides images and meshes, one module each: the GAMES202
// homework's prt.xml, light.txt and transport.txt (conventions section 4), and prt's binary
// per-vertex transport file (docs/formats.md). This header includes all four.
#pragma once

#include "io/homework_xml.hpp"
#include "io/light_txt.hpp"
#include "io/prtt.hpp"
#include "io/transport_txt.hpp"
