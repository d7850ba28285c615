// Device listing and selection.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "clshade/context.hpp"
#include "clshade/errors.hpp"

namespace clshade {
namespace {

TEST(Device, ListsAtLeastOneDeviceWithItsCapabilities) {
  auto devices = list_devices();
  ASSERT_FALSE(devices.empty());
  const DeviceInfo& d = devices.front();
  EXPECT_FALSE(d.platform_name.empty());
  EXPECT_FALSE(d.device_name.empty());
  EXPECT_GE(d.preferred_vector_width_float, 1u);
  EXPECT_GE(d.compute_units, 1u);
  EXPECT_NE(d.describe().find(d.device_name), std::string::npos);
}

TEST(Device, SelectsByIndexKindAndNameSubstring) {
  auto devices = list_devices();
  const DeviceInfo& first = devices.front();
  const std::string index =
      std::to_string(first.platform_index) + ":" + std::to_string(first.device_index);
  EXPECT_EQ(select_device(index).device_name, first.device_name);
  // A case-insensitive piece of the name finds the device.
  std::string piece = first.device_name.substr(0, 6);
  for (auto& c : piece) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(select_device(piece).device_name, first.device_name);
  if (first.is_cpu) {
    EXPECT_TRUE(select_device("cpu").is_cpu);
  }
}

TEST(Device, DefaultPrefersAGpuThenACpu) {
  auto devices = list_devices();
  bool any_gpu = false;
  for (const auto& d : devices) any_gpu |= d.is_gpu;
  unsetenv("CLSHADE_DEVICE");
  DeviceInfo chosen = select_device("");
  if (any_gpu) {
    EXPECT_TRUE(chosen.is_gpu);
  } else {
    EXPECT_TRUE(chosen.is_cpu);
  }
}

// Sets CLSHADE_DEVICE for one test and restores it: the tests of a suite share a process.
class ScopedDeviceVariable {
 public:
  explicit ScopedDeviceVariable(const std::string& value) {
    if (const char* old = std::getenv("CLSHADE_DEVICE")) old_ = old;
    setenv("CLSHADE_DEVICE", value.c_str(), 1);
  }
  ~ScopedDeviceVariable() {
    if (old_.empty())
      unsetenv("CLSHADE_DEVICE");
    else
      setenv("CLSHADE_DEVICE", old_.c_str(), 1);
  }

 private:
  std::string old_;
};

TEST(Device, EnvironmentVariableSelectsWhenNoSelectorIsGiven) {
  // A selector that matches nothing proves the variable is read, whatever devices the machine
  // has: without it, select_device("") would return the default device.
  {
    ScopedDeviceVariable env("no-such-device-from-the-environment");
    try {
      select_device("");
      FAIL() << "CLSHADE_DEVICE was not consulted";
    } catch (const DeviceError& e) {
      EXPECT_NE(std::string(e.what()).find("no-such-device-from-the-environment"),
                std::string::npos)
          << e.what();
    }
    // An explicit selector wins over the variable.
    const DeviceInfo first = list_devices().front();
    EXPECT_EQ(select_device(std::to_string(first.platform_index) + ":" +
                            std::to_string(first.device_index))
                  .device_name,
              first.device_name);
  }
  // Every device can be chosen through the variable, by its index.
  for (const DeviceInfo& d : list_devices()) {
    ScopedDeviceVariable env(std::to_string(d.platform_index) + ":" +
                             std::to_string(d.device_index));
    const DeviceInfo chosen = select_device("");
    EXPECT_EQ(chosen.platform_index, d.platform_index);
    EXPECT_EQ(chosen.device_index, d.device_index);
  }
}

TEST(Device, UnknownSelectorThrowsAndListsTheDevices) {
  try {
    select_device("no-such-device-anywhere");
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no OpenCL device matches 'no-such-device-anywhere'"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find(list_devices().front().device_name), std::string::npos) << msg;
  }
  EXPECT_THROW(select_device("99:0"), DeviceError);
}

TEST(Device, ContextReportsTheDeviceItOpened) {
  Context ctx("0:0");
  EXPECT_EQ(ctx.device().platform_index, 0u);
  EXPECT_EQ(ctx.device().device_index, 0u);
}

}  // namespace
}  // namespace clshade
