// kip_video: the thin extern "C" shim over OpenCV (see kip_video.h).
// Only calls into OpenCV and the translation of its failures into kip_error
// statuses live here; every decision about film is made in C.
#include "kip_video.h"

// kip_error.h is C11; its _Noreturn is spelt [[noreturn]] in C++.
#define _Noreturn [[noreturn]]
extern "C" {
#include "kip_error.h"
#include "kip_outfile.h"
}
#undef _Noreturn

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace {

// Decoders print their own complaints on stderr; a kipup program owes its
// user exactly one line, so OpenCV's and FFmpeg's logs are turned off and
// their failures come back as our statuses.
void quiet_opencv() {
  static bool done = false;
  if (done)
    return;
  done = true;
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  setenv("OPENCV_VIDEOIO_DEBUG", "0", 0);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
}

// The signals kip_outfile cleans up after, held off while a temporary
// changes hands (created but not yet registered, renamed into place).
struct signal_block {
  sigset_t old;
  signal_block() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(SIG_BLOCK, &set, &old);
  }
  ~signal_block() {
    sigprocmask(SIG_SETMASK, &old, nullptr);
  }
};

bool is_dir(const std::string &p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool exists(const std::string &p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

// The name ends in ext, in any case.
bool ends_with(const std::string &p, const char *ext) {
  std::string low = p;
  std::transform(low.begin(), low.end(), low.begin(), ::tolower);
  size_t n = strlen(ext);
  return low.size() > n && low.compare(low.size() - n, n, ext) == 0;
}

bool has_image_ext(const std::string &p) {
  static const char *ext[] = {".png",  ".jpg", ".jpeg", ".tif",
                              ".tiff", ".bmp", ".pgm"};
  for (const char *e : ext)
    if (ends_with(p, e))
      return true;
  return false;
}

std::string format_index(const std::string &pattern, int i) {
  char buf[4096];
  snprintf(buf, sizeof buf, pattern.c_str(), i);
  return buf;
}

// Copy a decoded image into a grey kip_frame (reallocating as needed).
int to_frame(const cv::Mat &m, kip_frame *f) {
  cv::Mat g;
  if (m.channels() == 1)
    g = m;
  else if (m.channels() == 3)
    cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  else
    cv::cvtColor(m, g, cv::COLOR_BGRA2GRAY);
  if (g.depth() != CV_8U)
    g.convertTo(g, CV_8U, g.depth() == CV_16U ? 1.0 / 257 : 1.0);
  if (f->w != g.cols || f->h != g.rows || !f->px) {
    kip_frame_free(f);
    if (kip_frame_alloc(f, g.cols, g.rows))
      return KIP_ESYSTEM;
  }
  for (int y = 0; y < g.rows; y++)
    memcpy(f->px + (size_t)y * g.cols, g.ptr(y), (size_t)g.cols);
  return KIP_OK;
}

} // namespace

struct kip_vreader {
  std::string path;
  std::vector<std::string> files; // image sequence, in order
  bool pattern = false;           // files found one by one from a pattern
  int first = 0;                  // pattern: first index
  cv::VideoCapture cap;           // video file
  bool is_video = false;
  int next = 0; // index of the next frame
  int hint = -1;
  double fps = 0;
  char codec[8] = ""; // the video's fourcc, printable; "images" for files
};

struct kip_vwriter {
  std::string path, tmp; // final and temporary names (file or directory)
  std::string pattern;   // PNG sequence: tmp directory + file pattern
  cv::VideoWriter vw;
  bool png = false;
  bool finished_bad = false; // kip_vwriter_finish failed: tmp already gone
  bool h264 = false;         // "*.mp4": H.264, not MJPG
  int w = 0, h = 0, quality = 95, count = 0;
};

extern "C" {

int kip_frame_alloc(kip_frame *f, int w, int h) {
  f->w = w;
  f->h = h;
  f->px = (unsigned char *)calloc((size_t)w * h, 1);
  if (!f->px)
    return kip_error(KIP_ESYSTEM, "out of memory for a %dx%d frame", w, h);
  return KIP_OK;
}

void kip_frame_free(kip_frame *f) {
  free(f->px);
  f->px = nullptr;
  f->w = f->h = 0;
}

// A fourcc as text, its unprintable bytes as '?' ("" for none).
static void fourcc_text(unsigned cc, char out[8]) {
  for (int i = 0; i < 4; i++) {
    unsigned char c = (unsigned char)(cc >> (8 * i));
    out[i] = c >= 32 && c < 127 ? (char)c : '?';
  }
  out[4] = '\0';
  if (cc == 0)
    out[0] = '\0';
}

int kip_vreader_open(const char *path, kip_vreader **out) {
  quiet_opencv();
  *out = nullptr;
  kip_vreader *r = new (std::nothrow) kip_vreader;
  if (!r)
    return kip_error(KIP_ESYSTEM, "out of memory");
  r->path = path;
  std::string p = path;
  try {
    if (is_dir(p)) {
      std::vector<cv::String> all;
      cv::glob(p + "/*", all, false);
      for (auto &s : all)
        if (has_image_ext(s))
          r->files.push_back(s);
      std::sort(r->files.begin(), r->files.end());
      if (r->files.empty()) {
        delete r;
        return kip_error(KIP_EINPUT, "%s: no image files in the directory",
                         path);
      }
      r->hint = (int)r->files.size();
    } else if (p.find('%') != std::string::npos) {
      r->pattern = true;
      r->first = exists(format_index(p, 0)) ? 0 : 1;
      if (!exists(format_index(p, r->first))) {
        delete r;
        return kip_error(KIP_EINPUT, "%s: no frame %s (nor index 0)", path,
                         format_index(p, 1).c_str());
      }
    } else {
      if (!exists(p)) {
        delete r;
        return kip_error(KIP_EINPUT, "%s: cannot open: %s", path,
                         strerror(ENOENT));
      }
      r->is_video = true;
      // File backends only: CAP_ANY would also probe for cameras
      // (gphoto2, FireWire), slow and beside the point for a file.
      if (!r->cap.open(p, cv::CAP_FFMPEG) &&
          !r->cap.open(p, cv::CAP_OPENCV_MJPEG) &&
          !r->cap.open(p, cv::CAP_GSTREAMER)) {
        delete r;
        return kip_error(KIP_EINPUT, "%s: not a video OpenCV can open", path);
      }
      r->fps = r->cap.get(cv::CAP_PROP_FPS);
      fourcc_text((unsigned)r->cap.get(cv::CAP_PROP_FOURCC), r->codec);
      double n = r->cap.get(cv::CAP_PROP_FRAME_COUNT);
      r->hint = n > 0 ? (int)(n + 0.5) : -1;
    }
  } catch (const cv::Exception &e) {
    delete r;
    return kip_error(KIP_EINPUT, "%s: OpenCV cannot read it (%s)", path,
                     e.err.c_str());
  }
  *out = r;
  return KIP_OK;
}

int kip_vreader_next(kip_vreader *r, kip_frame *f, int *got) {
  *got = 0;
  int i = r->next;
  try {
    cv::Mat m;
    if (r->is_video) {
      if (!r->cap.read(m) || m.empty()) {
        if (r->hint > 0 && i < r->hint)
          return kip_error(KIP_EINPUT,
                           "%s: frame %d: cannot decode (truncated or corrupt "
                           "video: the container announces %d frames)",
                           r->path.c_str(), i, r->hint);
        return KIP_OK;
      }
    } else {
      std::string file;
      if (r->pattern) {
        file = format_index(r->path, r->first + i);
        if (!exists(file))
          return KIP_OK;
      } else {
        if ((size_t)i >= r->files.size())
          return KIP_OK;
        file = r->files[i];
      }
      m = cv::imread(file, cv::IMREAD_UNCHANGED);
      if (m.empty())
        return kip_error(KIP_EINPUT, "%s: frame %d: cannot decode %s",
                         r->path.c_str(), i, file.c_str());
    }
    if (to_frame(m, f))
      return KIP_ESYSTEM;
  } catch (const cv::Exception &e) {
    return kip_error(KIP_EINPUT, "%s: frame %d: OpenCV cannot decode it (%s)",
                     r->path.c_str(), i, e.err.c_str());
  }
  r->next++;
  *got = 1;
  return KIP_OK;
}

double kip_vreader_nominal_fps(const kip_vreader *r) {
  return r->fps;
}
const char *kip_vreader_codec(const kip_vreader *r) {
  return r->is_video ? r->codec : "images";
}
int kip_vreader_inter_frame(const kip_vreader *r) {
  // Codecs that code each frame alone: JPEG's kin, lossless and raw
  // ones.  Any other (H.264, HEVC, MPEG-4, VP8/9, AV1, ...), or none
  // named, counts as predicting frames from others: its error model
  // claims more (uncert.c), the safe side where the codec is not known.
  static const char *intra[] = {"MJPG", "mjpg", "MJPA", "AVRn", "jpeg",
                                "FFV1", "I420", "Y800", "GREY", "IYUV",
                                "raw ", "png ", "MPNG", "HFYU", "ffvh"};
  if (!r->is_video)
    return 0;
  for (const char *c : intra)
    if (strcmp(r->codec, c) == 0)
      return 0;
  return 1;
}
int kip_vreader_frame_hint(const kip_vreader *r) {
  return r->hint;
}
void kip_vreader_close(kip_vreader *r) {
  delete r;
}

int kip_vwriter_open(const char *path, int w, int h, double fps, int quality,
                     kip_vwriter **out) {
  quiet_opencv();
  *out = nullptr;
  std::string p = path;
  kip_vwriter *wr = new (std::nothrow) kip_vwriter;
  if (!wr)
    return kip_error(KIP_ESYSTEM, "out of memory");
  wr->path = p;
  wr->w = w;
  wr->h = h;
  wr->quality = quality;
  size_t slash = p.rfind('/');
  std::string dir = slash == std::string::npos ? "" : p.substr(0, slash + 1);
  std::string base = slash == std::string::npos ? p : p.substr(slash + 1);
  if (p.find('%') != std::string::npos) {
    // A PNG sequence: the frames go into a hidden directory beside the
    // target directory, which replaces the target at commit.
    if (dir.empty() || base.find('%') == std::string::npos ||
        dir.find('%') != std::string::npos) {
      delete wr;
      return kip_error(KIP_EUSAGE,
                       "%s: a PNG sequence is DIR/PATTERN, e.g. dir/%%04d.png",
                       path);
    }
    wr->png = true;
    std::string target = dir.substr(0, dir.size() - 1);
    size_t s2 = target.rfind('/');
    std::string parent =
        s2 == std::string::npos ? "" : target.substr(0, s2 + 1);
    std::string leaf = s2 == std::string::npos ? target : target.substr(s2 + 1);
    std::string templ = parent + "." + leaf + ".XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    signal_block hold;
    if (!mkdtemp(buf.data())) {
      int e = errno;
      delete wr;
      return kip_error(KIP_ESYSTEM, "%s: cannot create output: %s",
                       target.c_str(), strerror(e));
    }
    wr->tmp = buf.data();
    // A signal mid-take removes the frames written so far.
    if (kip_outfile_track(wr->tmp.c_str(), 1)) {
      rmdir(wr->tmp.c_str());
      delete wr;
      return KIP_ESYSTEM;
    }
    wr->path = target;
    wr->pattern = wr->tmp + "/" + base;
  } else {
    // The container follows the name: another name would hold an AVI
    // that says it is something else.
    if (!ends_with(p, ".avi") && !ends_with(p, ".mp4")) {
      delete wr;
      return kip_error(KIP_EUSAGE,
                       "%s: want NAME.avi (MJPG), NAME.mp4 (H.264) or "
                       "DIR/%%04d.png (a PNG sequence)",
                       path);
    }
    wr->h264 = ends_with(p, ".mp4");
    std::string templ = dir + "." + base + ".XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    {
      signal_block hold;
      int fd = mkstemp(buf.data());
      if (fd < 0) {
        int e = errno;
        delete wr;
        return kip_error(KIP_ESYSTEM, "%s: cannot create output: %s", path,
                         strerror(e));
      }
      close(fd);
      // The writer picks the container from the name: keep it last.
      wr->tmp = std::string(buf.data()) + (wr->h264 ? ".mp4" : ".avi");
      int bad = kip_outfile_track(wr->tmp.c_str(), 0);
      unlink(buf.data());
      if (bad) {
        delete wr;
        return KIP_ESYSTEM;
      }
    }
    try {
      // FFmpeg's MJPEG encoder: OpenCV's built-in one (CAP_OPENCV_MJPEG)
      // writes frames that libjpeg and FFmpeg report as corrupt.
      // H.264 in MP4 (FFmpeg's libx264, its rate control as OpenCV sets
      // it): the inter-frame codec of phones and camcorders, whose
      // artefacts follow the motion, unlike MJPG's.
      int cc = wr->h264 ? cv::VideoWriter::fourcc('a', 'v', 'c', '1')
                        : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
      wr->vw.open(wr->tmp, cv::CAP_FFMPEG, cc, fps, cv::Size(w, h), true);
    } catch (const cv::Exception &e) {
    }
    if (!wr->vw.isOpened()) {
      const char *what = wr->h264 ? "H.264 MP4" : "MJPG AVI";
      unlink(wr->tmp.c_str());
      kip_outfile_forget(wr->tmp.c_str());
      delete wr;
      return kip_error(KIP_ESYSTEM, "%s: OpenCV cannot write %s here", path,
                       what);
    }
  }
  *out = wr;
  return KIP_OK;
}

int kip_vwriter_write(kip_vwriter *wr, const kip_frame *f) {
  if (f->w != wr->w || f->h != wr->h)
    return kip_error(KIP_EINPUT, "%s: frame %d is %dx%d, the take %dx%d",
                     wr->path.c_str(), wr->count, f->w, f->h, wr->w, wr->h);
  cv::Mat m(f->h, f->w, CV_8UC1, f->px);
  try {
    if (wr->png) {
      if (!cv::imwrite(format_index(wr->pattern, wr->count), m))
        return kip_error(KIP_ESYSTEM, "%s: cannot write frame %d",
                         wr->path.c_str(), wr->count);
    } else {
      // Three equal channels: every decoder reads them, and after chroma
      // subsampling they cost little more than grey.
      cv::Mat bgr;
      cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
      wr->vw.write(bgr);
    }
  } catch (const cv::Exception &e) {
    return kip_error(KIP_ESYSTEM, "%s: frame %d: %s", wr->path.c_str(),
                     wr->count, e.err.c_str());
  }
  wr->count++;
  return KIP_OK;
}

static void remove_tmp(kip_vwriter *wr) {
  signal_block hold;
  kip_outfile_forget(wr->tmp.c_str());
  if (wr->png) {
    std::vector<cv::String> all;
    try {
      cv::glob(wr->tmp + "/*", all, false);
    } catch (const cv::Exception &) {
    }
    for (auto &s : all)
      unlink(s.c_str());
    rmdir(wr->tmp.c_str());
  } else {
    unlink(wr->tmp.c_str());
  }
}

// FFmpeg's writer reports no error (a full disk truncates the file
// silently, and the header, rewritten at the start, still counts every
// frame), so the take is read again: every frame written must come back
// before it may replace anything.  grab() only demuxes: a few ms a take.
static int verify_avi(const kip_vwriter *wr) {
  int n = -1;
  try {
    cv::VideoCapture cap(wr->tmp, cv::CAP_FFMPEG);
    if (cap.isOpened())
      for (n = 0; n <= wr->count && cap.grab(); n++) {
      }
  } catch (const cv::Exception &) {
    n = -1;
  }
  if (n != wr->count)
    return kip_error(KIP_ESYSTEM,
                     "%s: write failed: the video reads back with %d of %d "
                     "frames (disk full?)",
                     wr->path.c_str(), n, wr->count);
  return KIP_OK;
}

int kip_vwriter_finish(kip_vwriter *wr, kip_outfile_ready *r) {
  int st = KIP_OK;
  if (!wr->png) {
    wr->vw.release();
    if (wr->count > 0)
      st = verify_avi(wr);
    if (!st)
      chmod(wr->tmp.c_str(), 0644);
  }
  if (st) {
    remove_tmp(wr);
    wr->finished_bad = true;
    return st;
  }
  *r = kip_outfile_ready{wr->tmp.c_str(), wr->path.c_str(), wr->png ? 1 : 0};
  return KIP_OK;
}

void kip_vwriter_release(kip_vwriter *wr) {
  kip_outfile_forget(wr->tmp.c_str());
  delete wr;
}

int kip_vwriter_commit(kip_vwriter *wr) {
  kip_outfile_ready r;
  int st = kip_vwriter_finish(wr, &r);
  if (!st)
    st = kip_outfile_publish(&r, 1);
  if (st)
    kip_vwriter_abort(wr);
  else
    kip_vwriter_release(wr);
  return st;
}

void kip_vwriter_abort(kip_vwriter *wr) {
  if (!wr)
    return;
  if (!wr->finished_bad) {
    if (!wr->png)
      wr->vw.release();
    remove_tmp(wr);
  }
  delete wr;
}

int kip_video_add_noise(float *img, int w, int h, double sigma,
                        unsigned long long seed) {
  cv::Mat m(h, w, CV_32FC1, img), n(h, w, CV_32FC1);
  cv::RNG rng((uint64)seed);
  rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
  m += n;
  return KIP_OK;
}

int kip_video_jpeg_roundtrip(kip_frame *f, int quality) {
  cv::Mat m(f->h, f->w, CV_8UC1, f->px);
  std::vector<uchar> buf;
  try {
    cv::imencode(".jpg", m, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
    cv::Mat d = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
    if (d.empty() || d.cols != f->w || d.rows != f->h)
      return kip_error(KIP_ESYSTEM, "JPEG round trip failed");
    d.copyTo(m);
  } catch (const cv::Exception &e) {
    return kip_error(KIP_ESYSTEM, "JPEG round trip failed: %s", e.err.c_str());
  }
  return KIP_OK;
}

int kip_video_tophat(const kip_frame *f, int k, unsigned char *out) {
  cv::Mat src(f->h, f->w, CV_8UC1, f->px), dst(f->h, f->w, CV_8UC1, out);
  cv::Mat el = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  cv::morphologyEx(src, dst, cv::MORPH_TOPHAT, el);
  return KIP_OK;
}

int kip_video_components(const unsigned char *mask, int w, int h, int *labels,
                         kip_blob **blobs, int *n) {
  return kip_video_components_roi(mask, w, h, 0, 0, w, h, labels, blobs, n);
}

int kip_video_components_roi(const unsigned char *mask, int w, int h, int x0,
                             int y0, int rw, int rh, int *labels,
                             kip_blob **blobs, int *n) {
  *n = 0;
  *blobs = nullptr;
  if (x0 < 0 || y0 < 0 || rw < 0 || rh < 0 || x0 + rw > w || y0 + rh > h)
    return kip_error(KIP_EUSAGE, "components: region outside the image");
  if (rw == 0 || rh == 0) {
    *blobs = (kip_blob *)malloc(sizeof **blobs);
    return *blobs ? KIP_OK : kip_error(KIP_ESYSTEM, "out of memory");
  }
  cv::Mat full(h, w, CV_8UC1, (void *)mask), labfull(h, w, CV_32SC1, labels);
  cv::Rect r(x0, y0, rw, rh);
  cv::Mat m = full(r), lab = labfull(r);
  cv::Mat stats, cent;
  // The sequential algorithm: a frame's mask is small and sparse, and a
  // parallel pass costs more in threads than it saves.
  int k = cv::connectedComponentsWithStats(m, lab, stats, cent, 8, CV_32S,
                                           cv::CCL_SAUF);
  *n = k - 1;
  *blobs = (kip_blob *)malloc(sizeof **blobs * (size_t)(k > 1 ? k - 1 : 1));
  if (!*blobs)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int i = 1; i < k; i++) {
    kip_blob *b = &(*blobs)[i - 1];
    b->x = x0 + stats.at<int>(i, cv::CC_STAT_LEFT);
    b->y = y0 + stats.at<int>(i, cv::CC_STAT_TOP);
    b->w = stats.at<int>(i, cv::CC_STAT_WIDTH);
    b->h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    b->area = stats.at<int>(i, cv::CC_STAT_AREA);
  }
  return KIP_OK;
}

struct kip_window {
  std::string name;
  std::deque<cv::Point> clicks;
  bool shown = false;
};

static void on_mouse(int event, int x, int y, int, void *arg) {
  kip_window *w = static_cast<kip_window *>(arg);
  if (event == cv::EVENT_LBUTTONDOWN)
    w->clicks.push_back(cv::Point(x, y));
}

int kip_window_open(const char *title, kip_window **out) {
  *out = nullptr;
  // Qt would abort the process without a display: refuse first.
  const char *d = getenv("DISPLAY");
  if (!d || !*d)
    return kip_error(KIP_EUSAGE, "no display (DISPLAY is not set): the "
                                 "review window needs one");
  kip_window *w = new (std::nothrow) kip_window;
  if (!w)
    return kip_error(KIP_ESYSTEM, "out of memory");
  w->name = title;
  try {
    cv::namedWindow(w->name, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
    cv::setMouseCallback(w->name, on_mouse, w);
  } catch (const cv::Exception &e) {
    delete w;
    return kip_error(KIP_ESYSTEM, "cannot open a window: %s", e.err.c_str());
  }
  *out = w;
  return KIP_OK;
}

int kip_window_show(kip_window *win, const unsigned char *px, int w, int h,
                    int stride) {
  try {
    cv::Mat bgra(h, w, CV_8UC4, const_cast<unsigned char *>(px),
                 (size_t)stride);
    cv::Mat bgr;
    cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
    cv::imshow(win->name, bgr);
    win->shown = true;
  } catch (const cv::Exception &e) {
    return kip_error(KIP_ESYSTEM, "cannot show the frame: %s", e.err.c_str());
  }
  return KIP_OK;
}

int kip_window_wait(kip_window *win, int ms, int *kind, int *key, int *x,
                    int *y) {
  *kind = KIP_WIN_NONE;
  try {
    if (win->clicks.empty()) {
      int k = cv::waitKey(ms < 1 ? 1 : ms);
      if (k >= 0) {
        *kind = KIP_WIN_KEY;
        *key = k & 0xffff;
        return KIP_OK;
      }
    }
    if (!win->clicks.empty()) {
      *kind = KIP_WIN_CLICK;
      *x = win->clicks.front().x;
      *y = win->clicks.front().y;
      win->clicks.pop_front();
      return KIP_OK;
    }
    if (win->shown &&
        cv::getWindowProperty(win->name, cv::WND_PROP_VISIBLE) < 1)
      *kind = KIP_WIN_CLOSED;
  } catch (const cv::Exception &e) {
    *kind = KIP_WIN_CLOSED;
  }
  return KIP_OK;
}

void kip_window_close(kip_window *win) {
  if (!win)
    return;
  try {
    cv::destroyWindow(win->name);
    cv::waitKey(1);
  } catch (const cv::Exception &) {
  }
  delete win;
}

} // extern "C"
