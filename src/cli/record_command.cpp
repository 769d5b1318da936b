// kinect3d record --device SPEC --out DIR: writes frames of any RGB-D device (rgbd_device.h) as a views
// folder with camera.yaml. Stops after --frames views, at the end of a recording, or on Ctrl-C.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>

#include "cli/command.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/rgbd_device.h"
#include "kinect3d_capture/views_folder.h"

namespace kinect3d::cli {
namespace {

std::atomic<bool> interrupted{false};

int runRecord(int argc, char** argv) {
  po::options_description options("record options");
  std::string spec, out, mode;
  size_t frames = 0, every = 1;
  double grab_timeout = 1.0, stall_timeout = 10.0;
  DeviceOptions device_options;
  options.add_options()("device", po::value(&spec)->required(),
                        "openni2[:<uri|file.oni>], freenect[:<index>], sim:<views folder> or dataset:<folder>")(
      "out", po::value(&out)->required(), "views folder to write (rgb/, depth/ in mm, camera.yaml)")(
      "frames", po::value(&frames)->default_value(0), "stop after this many views (0 = until the end or Ctrl-C)")(
      "every", po::value(&every)->default_value(1), "keep every K-th frame of the stream")(
      "mode", po::value(&mode)->default_value(""), "WIDTHxHEIGHT@FPS (default 640x480@30 when offered)")(
      "realtime", po::bool_switch(&device_options.realtime),
      "play recordings at their own pace (default: as fast as they are written)")(
      "rate", po::value(&device_options.rate)->default_value(30.0), "folder playback rate with --realtime (Hz)")(
      "rgb_camera_info", po::value(&device_options.rgb_camera_info)->default_value(""),
      "camera_info YAML for the colour camera (the registered frames)")(
      "depth_camera_info", po::value(&device_options.depth_camera_info)->default_value(""),
      "camera_info YAML for the depth camera (freenect: before registration)")(
      "grab_timeout", po::value(&grab_timeout)->default_value(1.0), "seconds to wait for one frame")(
      "stall_timeout", po::value(&stall_timeout)->default_value(10.0),
      "give up when a live device sends nothing for this long (s)");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv, "record --device SPEC --out DIR [--frames N] [--every K]", options, pos, &vm)) return 0;
  if (every < 1) throw po::error("--every must be >= 1");
  device_options.mode = DeviceMode::parse(mode);

  auto device = createDevice(spec, device_options);
  device->open();
  const CameraIntrinsics k = device->intrinsics();
  std::printf("%s: %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f\n", device->description().c_str(), k.width, k.height, k.fx,
              k.fy, k.cx, k.cy);
  ViewsFolderWriter writer(out, k);
  interrupted = false;
  auto previous = std::signal(SIGINT, [](int) { interrupted = true; });
  device->start();
  size_t seen = 0;
  double silent = 0;
  RGBDFrame frame;
  std::string ended = "Ctrl-C";
  while (!interrupted) {
    const GrabResult r = device->grab(&frame, grab_timeout);
    if (r == GrabResult::kEndOfStream) {
      ended = "end of recording";
      break;
    }
    if (r == GrabResult::kTimeout) {
      silent += grab_timeout;
      std::fprintf(stderr, "warning: no frame from %s for %.0f s\n", device->description().c_str(), silent);
      if (stall_timeout > 0 && silent >= stall_timeout) {
        device->stop();
        std::signal(SIGINT, previous);
        throw InputError(device->description() + ": no frame for " + std::to_string(silent) +
                         " s (unplugged or stalled?); " + std::to_string(writer.written()) + " views written to " +
                         out);
      }
      continue;
    }
    silent = 0;
    if (seen++ % every != 0) continue;
    frame.view_id = static_cast<uint32_t>(writer.written());
    writer.write(frame);
    if (frames > 0 && writer.written() >= frames) {
      ended = std::to_string(frames) + " views";
      break;
    }
  }
  device->stop();
  std::signal(SIGINT, previous);
  std::printf("%s: %zu views of %zu frames written (%s)\n", out.c_str(), writer.written(), seen, ended.c_str());
  return writer.written() > 0 ? 0 : 1;
}

}  // namespace

KINECT3D_COMMAND("record", "write the frames of a device (OpenNI2, freenect, sim) as a views folder", runRecord);

}  // namespace kinect3d::cli
