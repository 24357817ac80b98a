// The renderer's GLSL 3.30 programs and their compilation.

#include <algorithm>
#include <string>
#include <vector>

#include "gl_program.hpp"
#include "knitsim/render/render_error.hpp"

namespace knitsim::render::detail {

// --- Yarn surfaces: one loop mesh, instanced per loop -------------------------------------------

const char* const kMeshVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in float aOcclusion;
layout(location = 3) in vec3 iOffset;   // per instance: origin + loopOffset(i, j)
layout(location = 4) in vec3 iColor;    // per instance: the yarn's colour (sRGB)
layout(location = 5) in uint iCourse;   // per instance: the course
layout(location = 6) in vec3 aTangent;  // along the yarn or ply; zero: the plain highlight
layout(location = 7) in float aFibrePhase;  // 2π a groove, constant along a fibre
uniform mat4 uView;
uniform mat4 uViewProjection;
uniform mat4 uLightViewProjection;  // world to the key light's shadow map, [0, 1]³
uniform float uShadowNormalOffset;  // mm along the normal: receivers sample off their surface
out vec3 vPositionEye;
out vec3 vNormalEye;
out vec3 vTangentEye;
out vec3 vColor;
out float vOcclusion;
out vec3 vShadowCoord;
out float vFibrePhase;
flat out uint vCourse;
void main() {
  vec4 world = vec4(aPosition + iOffset, 1.0);
  vPositionEye = (uView * world).xyz;
  vNormalEye = mat3(uView) * aNormal;  // the view is a rotation plus a translation
  vTangentEye = mat3(uView) * aTangent;
  vColor = iColor;
  vOcclusion = aOcclusion;
  vCourse = iCourse;
  vShadowCoord = (uLightViewProjection * vec4(world.xyz + uShadowNormalOffset * aNormal, 1.0)).xyz;
  vFibrePhase = aFibrePhase;
  gl_Position = uViewProjection * world;
}
)";

// The key light's depth pass: the same vertices, the light's parallel projection, no colour.
const char* const kShadowVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 3) in vec3 iOffset;
uniform mat4 uLightViewProjection;
void main() { gl_Position = uLightViewProjection * vec4(aPosition + iOffset, 1.0); }
)";

const char* const kShadowFragmentShader = R"(#version 330 core
void main() {}
)";

// Lights are fixed to the camera, so the back view is lit as well as the front: a key light from
// the upper left, a weaker fill from the lower right, a sky/ground ambient term. Occlusion darkens
// the ambient and fill fully and the key partly: the crevices where one yarn passes under another.
// The key light is also shadowed: yarns cast shadows on each other through the shadow map.
const char* const kMeshShadedFragmentShader = R"(#version 330 core
in vec3 vPositionEye;
in vec3 vNormalEye;
in vec3 vTangentEye;
in vec3 vColor;
in float vOcclusion;
in vec3 vShadowCoord;
in float vFibrePhase;
flat in uint vCourse;
uniform float uOcclusionStrength;
uniform vec3 uKey;  // eye space, toward the key light
uniform bool uShadows;
uniform sampler2DShadow uShadowMap;
uniform float uShadowTexel;  // 1 / the map's side
uniform float uShadowBias;   // depth, in the map's [0, 1]
uniform bool uGrooves;
uniform float uGrooveTilt;   // radians: the normal's lean at a fibre's flank
out vec4 fragColor;

// The fraction of the key light that reaches this point: 3 × 3 bilinear comparisons (PCF), a
// penumbra of about three texels.
float keyVisibility() {
  if (!uShadows) return 1.0;
  vec3 p = vShadowCoord;
  if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) return 1.0;
  float lit = 0.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      lit += texture(uShadowMap, vec3(p.xy + 1.25 * uShadowTexel * vec2(dx, dy), p.z - uShadowBias));
  return lit / 9.0;
}

// Fibre grooves, a procedural normal map: across each fibre the normal leans from -tilt to +tilt
// toward the direction the phase grows (its surface gradient, from screen-space derivatives), as
// over a row of round fibres. Faded out where a groove is under 2 pixels (the map's mipmap).
vec3 fibreNormal(vec3 n) {
  float cycles = vFibrePhase * 0.15915494;
  float perPixel = fwidth(cycles);
  float fade = 1.0 - smoothstep(0.25, 0.5, perPixel);
  if (fade <= 0.0) return n;
  vec3 dpx = dFdx(vPositionEye);
  vec3 dpy = dFdy(vPositionEye);
  vec3 r1 = cross(dpy, n);
  vec3 r2 = cross(n, dpx);
  float det = dot(dpx, r1);
  if (abs(det) < 1e-20) return n;
  vec3 g = (dFdx(cycles) * r1 + dFdy(cycles) * r2) / det;
  g -= n * dot(n, g);
  if (dot(g, g) < 1e-20) return n;
  g = normalize(g);
  float x = fract(cycles) - 0.5;  // -0.5 to 0.5 across one fibre
  float lean = uGrooveTilt * fade * asin(clamp(2.0 * x, -1.0, 1.0)) / 1.5707963;
  return normalize(n * cos(lean) + g * sin(lean));
}

void main() {
  vec3 n = normalize(vNormalEye);
  if (!gl_FrontFacing) n = -n;  // the inside of a tube seen through its open end
  if (uGrooves && dot(vTangentEye, vTangentEye) > 0.25) n = fibreNormal(n);
  vec3 v = normalize(-vPositionEye);
  vec3 albedo = pow(vColor, vec3(2.2));
  float open = 1.0 - uOcclusionStrength * vOcclusion;
  vec3 key = uKey;
  const vec3 fill = normalize(vec3(0.60, -0.30, 0.74));
  float shadow = keyVisibility();
  float diffuseKey = max(dot(n, key), 0.0);
  float diffuseFill = max(dot(n, fill), 0.0);
  vec3 h = normalize(key + v);
  float specular = pow(max(dot(n, h), 0.0), 28.0) * 0.10;
  // Along a ply: Kajiya-Kay's highlight of a thin cylinder, sin(t, h)^p, narrow along the ply
  // and, because a ply is a tube and not a hair, held to the side of it that faces h (n·h); faded
  // out where the key light does not reach the surface.
  if (dot(vTangentEye, vTangentEye) > 0.25) {
    vec3 t = normalize(vTangentEye);
    float th = dot(t, h);
    specular = pow(sqrt(max(1.0 - th * th, 0.0)), 80.0) * pow(max(dot(n, h), 0.0), 6.0) * 0.10
             * smoothstep(0.0, 0.25, diffuseKey);
  }
  float sky = 0.5 + 0.5 * n.y;
  vec3 linear = albedo * (0.80 * diffuseKey * shadow * mix(0.45, 1.0, open)
                          + 0.28 * diffuseFill * open)
              + albedo * mix(0.08, 0.20, sky) * open
              + vec3(specular) * shadow * open;
  fragColor = vec4(pow(linear, vec3(1.0 / 2.2)), 1.0);
}
)";

// For the id pass of meshes and lines alike: course + 1, 0 being the background.
const char* const kCourseIdFragmentShader = R"(#version 330 core
flat in uint vCourse;
out uint fragCourse;
void main() { fragCourse = vCourse + 1u; }
)";

// --- Centrelines: line strips widened into screen-space quads -----------------------------------

const char* const kLineVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aColor;
layout(location = 2) in uint aCourse;
uniform mat4 uViewProjection;
out vec3 gColor;
flat out uint gCourse;
void main() {
  gColor = aColor;
  gCourse = aCourse;
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)";

// Core profiles need not draw lines wider than one pixel, so each segment becomes a quad.
const char* const kLineGeometryShader = R"(#version 330 core
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 uViewport;
uniform float uHalfWidth;  // pixels
in vec3 gColor[];
flat in uint gCourse[];
out vec3 vColor;
flat out uint vCourse;
void main() {
  vec4 a = gl_in[0].gl_Position;
  vec4 b = gl_in[1].gl_Position;
  if (a.w <= 0.0 || b.w <= 0.0) return;
  vec2 sa = a.xy / a.w * uViewport;
  vec2 sb = b.xy / b.w * uViewport;
  vec2 dir = sb - sa;
  if (dot(dir, dir) < 1e-12) dir = vec2(1.0, 0.0);
  // Half a width to each side and half a width past each end, so strips close at their joints.
  dir = normalize(dir);
  vec2 side = vec2(-dir.y, dir.x) * uHalfWidth;
  vec2 ext = dir * uHalfWidth;
  vec2 toClipA = 1.0 / uViewport * a.w;
  vec2 toClipB = 1.0 / uViewport * b.w;
  vec2 offs[4] = vec2[4](-ext + side, -ext - side, ext + side, ext - side);
  for (int k = 0; k < 4; ++k) {
    bool atB = k >= 2;
    vec4 p = atB ? b : a;
    p.xy += offs[k] * 2.0 * (atB ? toClipB : toClipA);
    gl_Position = p;
    vColor = gColor[atB ? 1 : 0];
    vCourse = gCourse[0];
    EmitVertex();
  }
  EndPrimitive();
}
)";

const char* const kLineFragmentShader = R"(#version 330 core
in vec3 vColor;
flat in uint vCourse;
out vec4 fragColor;
void main() { fragColor = vec4(vColor, 1.0); }
)";

// --- Data points: round dots -------------------------------------------------------------------

const char* const kMarkerVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
uniform mat4 uViewProjection;
void main() { gl_Position = uViewProjection * vec4(aPosition, 1.0); }
)";

const char* const kMarkerGeometryShader = R"(#version 330 core
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 uViewport;
uniform float uRadius;  // pixels
out vec2 vLocal;
void main() {
  vec4 c = gl_in[0].gl_Position;
  if (c.w <= 0.0) return;
  for (int k = 0; k < 4; ++k) {
    vec2 corner = vec2((k & 1) == 0 ? -1.0 : 1.0, k < 2 ? -1.0 : 1.0);
    // One pixel of margin for the smoothed rim.
    vec2 offset = corner * (uRadius + 1.0);
    gl_Position = c + vec4(offset * 2.0 / uViewport * c.w, 0.0, 0.0);
    vLocal = offset;
    EmitVertex();
  }
  EndPrimitive();
}
)";

const char* const kMarkerFragmentShader = R"(#version 330 core
in vec2 vLocal;
uniform float uRadius;
uniform vec3 uColor;
out vec4 fragColor;
void main() {
  float r = length(vLocal);
  if (r > uRadius + 0.5) discard;
  // A thin dark rim keeps dots legible on any line or background colour.
  float rim = smoothstep(uRadius - 1.6, uRadius - 0.6, r);
  fragColor = vec4(mix(uColor, uColor * 0.35, rim), 1.0);
}
)";

// --- Impostor: the periodic tile repeated over the fabric's mid-plane ---------------------------

const char* const kImpostorVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;  // world, in the plane z = T/2
uniform mat4 uViewProjection;
uniform vec2 uTileOrigin;
uniform vec2 uPeriod;
out vec2 vTile;
void main() {
  vTile = (aPosition.xy - uTileOrigin) / uPeriod;  // repeats: the texture wraps
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)";

// The tile holds colour premultiplied by coverage (drawn over transparent black), so its mipmaps
// average correctly and it is blended over the background as it is.
const char* const kImpostorFragmentShader = R"(#version 330 core
in vec2 vTile;
uniform sampler2D uTile;
out vec4 fragColor;
void main() {
  vec4 texel = texture(uTile, vTile);
  if (texel.a < 1.0 / 255.0) discard;
  fragColor = texel;
}
)";

// --- Compilation ---------------------------------------------------------------------------------

namespace {

GLuint compile(const char* program, GLenum stage, const char* source) {
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<size_t>(std::max(length, 1)));
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    glDeleteShader(shader);
    throw RenderError(std::string("cannot compile the ") + program + " shader: " + log.data());
  }
  return shader;
}

}  // namespace

Program::Program(const char* name, const char* vertex, const char* geometry, const char* fragment) {
  std::vector<GLuint> shaders;
  try {
    shaders.push_back(compile(name, GL_VERTEX_SHADER, vertex));
    if (geometry != nullptr) shaders.push_back(compile(name, GL_GEOMETRY_SHADER, geometry));
    shaders.push_back(compile(name, GL_FRAGMENT_SHADER, fragment));
  } catch (...) {
    for (GLuint s : shaders) glDeleteShader(s);
    throw;
  }
  id_ = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(id_, s);
  glLinkProgram(id_);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = GL_FALSE;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(id_, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<size_t>(std::max(length, 1)));
    glGetProgramInfoLog(id_, length, nullptr, log.data());
    glDeleteProgram(id_);
    throw RenderError(std::string("cannot link the ") + name + " shader: " + log.data());
  }
}

Program::~Program() { glDeleteProgram(id_); }

}  // namespace knitsim::render::detail
