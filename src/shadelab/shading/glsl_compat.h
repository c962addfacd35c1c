// Makes the GLSL subset used by shaders/shading/*.glsl compile as C++ with GLM. Include
// only from shading.h, which includes the shared file inside namespace shadelab::shading.
#pragma once

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#define SL_INLINE inline
#define SL_IN(Type) const Type&

namespace shadelab::shading {
using glm::abs;
using glm::acos;
using glm::asin;
using glm::atan;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::exp;
using glm::exp2;
using glm::floor;
using glm::length;
using glm::log2;
using glm::max;
using glm::min;
using glm::mix;
using glm::normalize;
using glm::pow;
using glm::reflect;
using glm::sqrt;
using glm::vec2;
using glm::vec3;
using glm::vec4;
}  // namespace shadelab::shading
