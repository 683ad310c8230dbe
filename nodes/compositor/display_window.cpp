#include "nodes/compositor/display_window.hpp"

#include <algorithm>
#include <vector>

#define GLFW_INCLUDE_NONE
#define GL_GLEXT_PROTOTYPES 1  // glWindowPos2i (GL 1.4): a raster position that is never clipped
#include <GL/gl.h>
#include <GL/glext.h>
#include <GLFW/glfw3.h>

namespace holo::compositor {

struct DisplayWindow::Impl {
    std::vector<GLFWwindow*> windows;
    int regions = 1;
    ~Impl() {
        for (GLFWwindow* w : windows)
            if (w) glfwDestroyWindow(w);
        glfwTerminate();
    }
};

Result<std::unique_ptr<DisplayWindow>> DisplayWindow::open(WindowMode mode, int monitor, int cw,
                                                           int ch, int regions,
                                                           const std::string& title) {
    if (!glfwInit()) {
        const char* why = nullptr;
        glfwGetError(&why);
        return make_error("GLFW could not initialise ({}); is DISPLAY set?", why ? why : "no reason given");
    }
    std::unique_ptr<DisplayWindow> d(new DisplayWindow());
    d->impl_ = std::make_unique<Impl>();
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    auto make = [&](int w, int h, GLFWmonitor* m, const std::string& name) -> GLFWwindow* {
        glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
        GLFWwindow* win = glfwCreateWindow(w, h, name.c_str(), m, nullptr);
        if (win) {
            glfwMakeContextCurrent(win);
            glfwSwapInterval(0);  // never wait for vblank: a late frame must not stall the node
        }
        return win;
    };
    if (mode == WindowMode::kWindow) {
        d->impl_->windows.push_back(make(cw, ch, nullptr, title));
    } else if (mode == WindowMode::kFullscreen) {
        if (monitor >= count) return make_error("monitor {} requested, {} connected", monitor, count);
        const GLFWvidmode* vm = glfwGetVideoMode(monitors[monitor]);
        d->impl_->windows.push_back(make(vm->width, vm->height, monitors[monitor], title));
    } else {
        if (monitor + regions > count)
            return make_error("{} monitors from {} requested, {} connected", regions, monitor, count);
        d->impl_->regions = regions;
        for (int k = 0; k < regions; ++k) {
            const GLFWvidmode* vm = glfwGetVideoMode(monitors[monitor + k]);
            d->impl_->windows.push_back(make(vm->width, vm->height, monitors[monitor + k],
                                             title + " view " + std::to_string(k)));
        }
    }
    for (GLFWwindow* w : d->impl_->windows) {
        if (!w) {
            const char* why = nullptr;
            glfwGetError(&why);
            return make_error("GLFW could not create a window: {}", why ? why : "no reason given");
        }
    }
    return d;
}

DisplayWindow::~DisplayWindow() = default;

bool DisplayWindow::closed() const {
    for (GLFWwindow* w : impl_->windows)
        if (!glfwWindowShouldClose(w)) return false;
    return true;
}

void DisplayWindow::present(const uint8_t* rgba, int width, int height) {
    const int n = int(impl_->windows.size());
    const int region_w = impl_->regions > 1 ? width / impl_->regions : width;
    for (int k = 0; k < n; ++k) {
        GLFWwindow* win = impl_->windows[size_t(k)];
        if (glfwWindowShouldClose(win)) continue;
        glfwMakeContextCurrent(win);
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(win, &fw, &fh);
        glViewport(0, 0, fw, fh);
        glClearColor(0, 0, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        // Fit the region, keep its aspect, centre it. Rows go top to bottom, so draw flipped from
        // the top-left corner.
        float s = std::min(float(fw) / float(region_w), float(fh) / float(height));
        int dw = int(float(region_w) * s), dh = int(float(height) * s);
        int x0 = (fw - dw) / 2, y0 = (fh - dh) / 2;
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, width);
        glPixelStorei(GL_UNPACK_SKIP_PIXELS, impl_->regions > 1 ? k * region_w : 0);
        glWindowPos2i(x0, fh - y0);
        glPixelZoom(s, -s);
        glDrawPixels(region_w, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
        glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
        glfwSwapBuffers(win);
    }
    glfwPollEvents();
}

}  // namespace holo::compositor
