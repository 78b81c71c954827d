#pragma once
// What rtapi_app and HAL give a kinematics module, for loading tricept_kins.so outside LinuxCNC
// (the harness, tests/linuxcnc/kins_harness.cpp, and the benchmark, bench/bench_linuxcnc.cpp):
// the few HAL and RTAPI functions the module calls, defined here (include this header in one file
// of an executable linked with ENABLE_EXPORTS, so that the module's references reach them), and
// the module opened with dlopen, its parameter set as rtapi_app sets it.
#include <dlfcn.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "emcpos.h"
extern "C" {
#include "hal.h"
#include "kinematics.h"
#include "rtapi.h"
}

namespace module_host {
inline std::string messages;  ///< what the module printed since the last load
inline int components = 0;
/// The module's output pins by name, as it made them (the latest load's): a test reads them.
inline std::map<std::string, hal_s32_t*> s32_pins;
inline std::map<std::string, hal_u32_t*> u32_pins;
inline std::map<std::string, hal_bit_t*> bit_pins;
inline std::map<std::string, hal_float_t*> float_pins;
}  // namespace module_host

extern "C" {
void rtapi_print_msg(msg_level_t, const char* fmt, ...) {
  char line[2048];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  module_host::messages += line;
}
int hal_init(const char*) { return ++module_host::components; }
int hal_ready(int) { return 0; }
int hal_exit(int) { return 0; }
void* hal_malloc(long int size) { return std::calloc(1, static_cast<size_t>(size)); }
int hal_pin_s32_new(const char* name, hal_pin_dir_t, hal_s32_t** p, int) {
  *p = static_cast<hal_s32_t*>(std::calloc(1, sizeof(hal_s32_t)));
  module_host::s32_pins[name] = *p;
  return 0;
}
int hal_pin_bit_new(const char* name, hal_pin_dir_t, hal_bit_t** p, int) {
  *p = static_cast<hal_bit_t*>(std::calloc(1, sizeof(hal_bit_t)));
  module_host::bit_pins[name] = *p;
  return 0;
}
int hal_pin_float_new(const char* name, hal_pin_dir_t, hal_float_t** p, int) {
  *p = static_cast<hal_float_t*>(std::calloc(1, sizeof(hal_float_t)));
  module_host::float_pins[name] = *p;
  return 0;
}
int hal_pin_u32_new(const char* name, hal_pin_dir_t, hal_u32_t** p, int) {
  *p = static_cast<hal_u32_t*>(std::calloc(1, sizeof(hal_u32_t)));
  module_host::u32_pins[name] = *p;
  return 0;
}
}

namespace module_host {

using Forward = int (*)(const double*, EmcPose*, const KINEMATICS_FORWARD_FLAGS*, KINEMATICS_INVERSE_FLAGS*);
using Inverse = int (*)(const EmcPose*, double*, const KINEMATICS_INVERSE_FLAGS*, KINEMATICS_FORWARD_FLAGS*);

template <class F>
F symbol(void* h, const char* name) {
  void* p = dlsym(h, name);
  if (!p) std::fprintf(stderr, "module_host: %s: not exported by the module\n", name);
  return reinterpret_cast<F>(p);
}

/// The module, opened; `ok` when every symbol LinuxCNC uses was found.
struct Module {
  void* handle = nullptr;
  char** config = nullptr;
  const char* config_type = nullptr;
  int (*main)() = nullptr;
  void (*exit)() = nullptr;
  Forward forward = nullptr;
  Inverse inverse = nullptr;
  KINEMATICS_TYPE (*type)() = nullptr;
  int (*switchable)() = nullptr;
  int (*kswitch)(int) = nullptr;
  bool ok = false;

  explicit Module(const std::string& path) {
    handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      std::fprintf(stderr, "module_host: %s\n", dlerror());
      return;
    }
    void** address = symbol<void**>(handle, "rtapi_info_address_config");
    const char** type_of_config = symbol<const char**>(handle, "rtapi_info_type_config");
    main = symbol<int (*)()>(handle, "rtapi_app_main");
    exit = symbol<void (*)()>(handle, "rtapi_app_exit");
    forward = symbol<Forward>(handle, "kinematicsForward");
    inverse = symbol<Inverse>(handle, "kinematicsInverse");
    type = symbol<KINEMATICS_TYPE (*)()>(handle, "kinematicsType");
    switchable = symbol<int (*)()>(handle, "kinematicsSwitchable");
    kswitch = symbol<int (*)(int)>(handle, "kinematicsSwitch");
    ok = address && type_of_config && main && exit && forward && inverse && type && switchable && kswitch;
    if (ok) {
      config = static_cast<char**>(*address);
      config_type = *type_of_config;
    }
  }

  /// rtapi_app_main with config=value, as `loadrt tricept_kins config=value`; its return code
  /// (what it printed: `messages`).
  int load(const std::string& value) {
    static std::vector<std::string> keep;  // the module keeps the pointer, as rtapi_app's strings live on
    keep.push_back(value);
    *config = &keep.back()[0];
    messages.clear();
    return main();
  }
};

}  // namespace module_host
