#pragma once
// Private: the GL headers with prototypes. Mesa's libOSMesa exports every GL entry point, so
// the renderer links against it directly instead of loading pointers with OSMesaGetProcAddress.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
