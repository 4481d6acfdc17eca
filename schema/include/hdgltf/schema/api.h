#pragma once
// Export macro for the hdgltf core library (the only macro the core defines).
#define HDGLTF_API __attribute__((visibility("default")))
