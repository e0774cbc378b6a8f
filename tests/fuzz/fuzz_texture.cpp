// libFuzzer target for embedded texture bytes (a GLB's or data URI's image): decoded by
// readColorTexture through OpenImageIO from memory, as the atlas bake does.
#include "fuzz_input.h"
#include "slitmap/util/error.h"
#include "slitmap/image/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slitmap;
  (void)fuzz::scratch();  // sets the memory budget
  TextureRef ref;
  ref.bytes.assign(data, data + size);
  ref.mime = size > 0 && data[0] == 0xff ? "image/jpeg" : "image/png";
  try {
    readColorTexture(ref, "fuzz.glb");
  } catch (const InputError&) {
  }
  return 0;
}
