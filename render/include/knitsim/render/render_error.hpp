#pragma once
// The renderer's exception: no OpenGL could be had, or the GL driver refused something.

#include "knitsim/errors.hpp"

namespace knitsim::render {

//! No usable OpenGL 3.3 core context, or a GL object (shader, framebuffer) could not be made.
//! A failure at run time, not bad input: the CLI exits with 1.
class RenderError : public Error {
 public:
  using Error::Error;
};

}  // namespace knitsim::render
