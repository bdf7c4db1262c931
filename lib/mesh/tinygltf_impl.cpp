// tinygltf's implementation (Debian's libtinygltf-dev header, 2.7.0), compiled here rather than
// linked from Debian's libtinygltf.so so that the fuzz and sanitizer builds instrument it too.
// Its JSON is nlohmann-json3-dev's and its image decoder is stb_image (libstb, already linked
// for lib/image; tinygltf's writer, never called, refers to libstb's stb_image_write).
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
