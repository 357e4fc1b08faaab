//! Host files over semihosting, as `embedded_io` byte streams: shared by
//! the replay follower and the closed-loop firmware.

use cortex_m_semihosting::syscall;

/// A semihosting I/O failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HostIoError;

impl embedded_io::Error for HostIoError {
    fn kind(&self) -> embedded_io::ErrorKind {
        embedded_io::ErrorKind::Other
    }
}

/// A host file over semihosting, as a byte stream.
pub struct HostFile(usize);

impl HostFile {
    /// Opens `name` (NUL-terminated) with a semihosting `mode`.
    pub fn open(name: &str, mode: usize) -> Result<Self, HostIoError> {
        debug_assert!(name.ends_with('\0'));
        // SAFETY: SYS_OPEN reads `name.len() - 1` bytes and the NUL from a valid string.
        let fd = unsafe { syscall!(OPEN, name.as_ptr(), mode, name.len() - 1) } as isize;
        if fd < 0 {
            Err(HostIoError)
        } else {
            Ok(Self(fd as usize))
        }
    }
}

impl embedded_io::ErrorType for HostFile {
    type Error = HostIoError;
}

impl embedded_io::Read for HostFile {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, HostIoError> {
        // SAFETY: SYS_READ writes at most `buf.len()` bytes into `buf`.
        let left = unsafe { syscall!(READ, self.0, buf.as_mut_ptr(), buf.len()) };
        if left > buf.len() {
            return Err(HostIoError);
        }
        Ok(buf.len() - left)
    }
}

impl embedded_io::Write for HostFile {
    fn write(&mut self, buf: &[u8]) -> Result<usize, HostIoError> {
        // SAFETY: SYS_WRITE reads `buf.len()` bytes from `buf`.
        let left = unsafe { syscall!(WRITE, self.0, buf.as_ptr(), buf.len()) };
        if left > buf.len() {
            return Err(HostIoError);
        }
        Ok(buf.len() - left)
    }

    fn flush(&mut self) -> Result<(), HostIoError> {
        Ok(())
    }
}

impl Drop for HostFile {
    fn drop(&mut self) {
        // SAFETY: closes a handle this value owns.
        unsafe { syscall!(CLOSE, self.0) };
    }
}
