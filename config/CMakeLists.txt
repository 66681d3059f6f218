# The gateway's settings: TOML load/validate/save, defaults. Uses protocol/ (frame and CAN layouts).
gyrogate_library(config DEPS gyrogate_base gyrogate_posix gyrogate_protocol tomlplusplus::tomlplusplus)
