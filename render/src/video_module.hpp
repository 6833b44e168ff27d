// The C interface of libpanservo_video.so (video_module.cpp), which FrameWriter loads with
// dlopen when a video is asked for.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" {
// A video file open for frames of width x height at fps; null with the reason in err.
void* panservo_video_open(const char* path, double fps, int width, int height, char* err,
                          std::size_t err_size);
// Appends an RGBA8 frame (top row first); 0, or -1 when the encoder failed.
int panservo_video_write(void* video, const std::uint8_t* rgba, int width, int height);
// Finishes the file, reads it back and frees the writer: 0 when every frame written is in the
// file, else -1 with the reason in err.
int panservo_video_close(void* video, char* err, std::size_t err_size);
}
