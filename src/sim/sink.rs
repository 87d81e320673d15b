//! Where the controller sends its trace samples and events: a file writer, memory (tests, the
//! REPL) or nowhere. The controller never knows which.

use std::io::Write;

use crate::sim::{Event, EventWriter, OutputError, TraceSample, TraceWriter};

/// Receives one trace row per control period.
pub trait TraceSink {
    /// Records one sample.
    fn sample(&mut self, sample: &TraceSample<'_>) -> Result<(), OutputError>;
    /// Flushes buffered output.
    fn finish(&mut self) -> Result<(), OutputError> {
        Ok(())
    }
}

/// Receives the events of a run, in time order.
pub trait EventSink {
    /// Records one event.
    fn event(&mut self, event: &Event) -> Result<(), OutputError>;
    /// Flushes buffered output.
    fn finish(&mut self) -> Result<(), OutputError> {
        Ok(())
    }
}

/// Discards everything.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullSink;

impl TraceSink for NullSink {
    fn sample(&mut self, _sample: &TraceSample<'_>) -> Result<(), OutputError> {
        Ok(())
    }
}

impl EventSink for NullSink {
    fn event(&mut self, _event: &Event) -> Result<(), OutputError> {
        Ok(())
    }
}

/// Keeps events in memory.
impl EventSink for Vec<Event> {
    fn event(&mut self, event: &Event) -> Result<(), OutputError> {
        self.push(event.clone());
        Ok(())
    }
}

/// A trace writer as a sink; `finish` flushes it. After `finish` the writer is gone and further
/// samples are dropped.
pub struct TraceFile<W: Write> {
    writer: Option<TraceWriter<W>>,
}

impl<W: Write> TraceFile<W> {
    /// Starts the trace (writes the header) for a robot with `joints` joints.
    pub fn new(out: W, joints: usize) -> Result<Self, OutputError> {
        Ok(TraceFile {
            writer: Some(TraceWriter::new(out, joints)?),
        })
    }

    /// A trace with the servo columns `m1..mn,e1..en` (`--servo pid`).
    pub fn with_servo_columns(out: W, joints: usize) -> Result<Self, OutputError> {
        Ok(TraceFile {
            writer: Some(TraceWriter::with_servo_columns(out, joints)?),
        })
    }
}

impl<W: Write> TraceSink for TraceFile<W> {
    fn sample(&mut self, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        match &mut self.writer {
            Some(writer) => writer.write(sample),
            None => Ok(()),
        }
    }

    fn finish(&mut self) -> Result<(), OutputError> {
        match self.writer.take() {
            Some(writer) => writer.finish().map(|_| ()),
            None => Ok(()),
        }
    }
}

/// An events writer as a sink.
pub struct EventFile<W: Write> {
    writer: Option<EventWriter<W>>,
}

impl<W: Write> EventFile<W> {
    /// An events file on `out`.
    pub fn new(out: W) -> Self {
        EventFile {
            writer: Some(EventWriter::new(out)),
        }
    }
}

impl<W: Write> EventSink for EventFile<W> {
    fn event(&mut self, event: &Event) -> Result<(), OutputError> {
        match &mut self.writer {
            Some(writer) => writer.write(event),
            None => Ok(()),
        }
    }

    fn finish(&mut self) -> Result<(), OutputError> {
        match self.writer.take() {
            Some(writer) => writer.finish().map(|_| ()),
            None => Ok(()),
        }
    }
}

/// A byte buffer shared between a sink (which writes) and its owner (who reads it after the
/// run, e.g. to write the file atomically).
#[derive(Debug, Clone, Default)]
pub struct SharedBuffer(pub std::rc::Rc<std::cell::RefCell<Vec<u8>>>);

impl SharedBuffer {
    /// The bytes written so far.
    pub fn bytes(&self) -> Vec<u8> {
        self.0.borrow().clone()
    }
}

impl Write for SharedBuffer {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
