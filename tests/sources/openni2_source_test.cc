// The openni2 FrameSource where no OpenNI2 camera and no writable recording exist
// (docs/sources.md, "openni2", says why OpenNI2 cannot write a recording here): a missing,
// foreign or corrupt .oni file and a missing device are clear errors, returned at once,
// without a crash or a hang.
#include <OniCAPI.h>
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "gausshand/sources/frame_source.h"
#include "support/test_folder.h"

namespace gausshand {
namespace {

// OpenNI2 loads its drivers (libPS1080.so, libOniFile.so, ...) with dlopen at initialize and
// unloads them at shutdown, while blocks they allocated stay referenced only from their
// static data: once a driver is unmapped, LeakSanitizer reports those (226 kB in 3152
// blocks, in an "<unknown module>" no suppression can name) and fails the sanitizer stage.
// Kept mapped (RTLD_NODELETE) for the test process, the blocks stay reachable, as they are
// in any program, which unloads the drivers only when it exits.
class KeepOpenNI2DriversMapped : public ::testing::Environment {
 public:
  void SetUp() override {
    Dl_info info;
    if (dladdr(reinterpret_cast<void*>(&oniInitialize), &info) == 0 || info.dli_fname == nullptr)
      return;
    const std::filesystem::path drivers =
        std::filesystem::path(info.dli_fname).parent_path() / "OpenNI2/Drivers";
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(drivers, ec))
      if (entry.path().extension() == ".so") dlopen(entry.path().c_str(), RTLD_NOW | RTLD_NODELETE);
  }
};
const auto* const kKeepDrivers = ::testing::AddGlobalTestEnvironment(new KeepOpenNI2DriversMapped);

Status OpenNamed(const std::string& name) {
  std::unique_ptr<FrameSource> source;
  FrameSourceOptions options;
  options.timeout_s = 1.0;
  const Status s = OpenFrameSource(name, options, &source);
  EXPECT_EQ(source == nullptr, !s.ok());
  return s;
}

TEST(OpenNI2Source, MissingForeignAndCorruptRecordingsAreClearErrors) {
  const std::string folder = testing_support::FreshTestFolder("sources_openni2");
  Status s = OpenNamed("openni2:" + folder + "/missing.oni");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "openni2 " + folder + "/missing.oni: file not found");

  const std::string png = folder + "/frame.oni";
  std::ofstream(png, std::ios::binary) << "\x89PNG\r\n\x1a\n not a recording";
  s = OpenNamed("openni2:" + png);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not an .oni recording"), std::string::npos) << s.message();

  // The right magic, then garbage: OpenNI2's file driver refuses it.
  const std::string corrupt = folder + "/corrupt.oni";
  std::ofstream out(corrupt, std::ios::binary);
  out << "NIR";
  for (int i = 0; i < 4000; ++i) out.put(static_cast<char>((i * 7919) & 0xff));
  out.close();
  s = OpenNamed("openni2:" + corrupt);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("openni2 " + corrupt + ": cannot open"), std::string::npos)
      << s.message();

  const std::string truncated = folder + "/truncated.oni";
  std::ofstream(truncated, std::ios::binary) << "NIR";
  s = OpenNamed("openni2:" + truncated);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "openni2 " + truncated + ": truncated (3 bytes)");
  std::ofstream(truncated, std::ios::binary) << "NIR\x05\x00";  // the header cut short
  s = OpenNamed("openni2:" + truncated);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cannot open"), std::string::npos) << s.message();
}

TEST(OpenNI2Source, NoDeviceIsAClearErrorWithoutWaiting) {
  // The test machines have no OpenNI2 camera; one plugged in would make this test moot.
  const Status s = OpenNamed("openni2");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "openni2 device: no OpenNI2 device connected");
}

}  // namespace
}  // namespace gausshand
