// libFuzzer target for the scene reader: any byte string, read as a .prm or (first byte odd) .json
// scene, must either give a scene or a dsem::InputError - never a crash, hang, sanitizer report or
// any other exception (which the program would report as an internal error).
//   tests/fuzz/run-scene-fuzzer [seconds]
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const bool json = size > 0 && (data[0] & 1);
  static const std::string base = "/dev/shm/dsemfem_fuzz_" + std::to_string(::getpid());
  const std::string file = base + (json ? ".json" : ".prm");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  }
  try
    {
      dsemfem::Scene scene;
      scene.read(file);
    }
  catch (const dsem::InputError &)
    {
      // The expected outcome for bad input.
    }
  catch (const std::exception &e)
    {
      std::fprintf(stderr, "unexpected exception (not an InputError): %s\n", e.what());
      std::abort();
    }
  std::remove(file.c_str());
  return 0;
}
