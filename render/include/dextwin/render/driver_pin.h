// keepGlDriversLoaded: keeps the GL driver modules the EGL vendor loaded (Mesa's *_dri.so,
// libgallium) loaded for the rest of the process.
//
// Call it after the first context is made (egl_context.h), in a process that makes and destroys
// contexts and then exits: the CLI, the tests. Why: eglTerminate of the last display dlcloses the
// driver, whose globals still point at caches it never frees; LeakSanitizer then reports those
// blocks as leaks and, the module being gone, cannot name it (the stack ends in an unmapped
// address), so no suppression can target them. With the driver resident its globals are scanned
// like any other and nothing is hidden from the leak check. It costs only the mapping, which a
// process that draws again would load again anyway.
#pragma once

namespace dextwin::render {

// Returns how many driver modules it marked (0 where none is loaded, e.g. before a context).
int keepGlDriversLoaded();

}  // namespace dextwin::render
