//! Values that flow along the graph's edges, and their content identities.
//!
//! A node's output is any Rust type implementing [`Data`]; the engine handles it type-erased as a
//! [`Value`]: shared, immutable, tagged with its type name, and identified by the BLAKE3 hash of
//! its canonical encoding. Equal hashes mean equal outputs, which is what early cut-off and the
//! disk cache rely on. This module does not know where values are stored; see `cache`.

use std::any::Any;
use std::fmt;
use std::io::Write;
use std::sync::Arc;

use serde::de::DeserializeOwned;
use serde::Serialize;

/// A 256-bit content or identity hash.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Hash(pub [u8; 32]);

impl Hash {
    pub fn of_bytes(bytes: &[u8]) -> Hash {
        Hash(*blake3::hash(bytes).as_bytes())
    }

    /// The hash of everything `hasher` was fed (equal to [`Hash::of_bytes`] of those bytes).
    pub fn from_hasher(hasher: &blake3::Hasher) -> Hash {
        Hash(*hasher.finalize().as_bytes())
    }

    pub fn to_hex(&self) -> String {
        blake3::Hash::from(self.0).to_hex().to_string()
    }

    pub fn from_hex(text: &str) -> Option<Hash> {
        blake3::Hash::from_hex(text.trim()).ok().map(|h| Hash(*h.as_bytes()))
    }

    /// The first 12 hex digits, for messages.
    pub fn short(&self) -> String {
        self.to_hex()[..12].to_string()
    }
}

impl fmt::Debug for Hash {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Hash({})", self.short())
    }
}

/// A type that can travel between nodes.
///
/// `TYPE` is the name users see in port signatures and error messages ("Mesh", "Partition").
/// The serde encoding must be deterministic (no hash-map iteration order in it), because its
/// hash is the value's identity.
pub trait Data: Serialize + DeserializeOwned + Send + Sync + 'static {
    const TYPE: &'static str;
}

/// How the engine names, encodes and decodes one [`Data`] type without knowing it.
#[derive(Clone, Copy)]
pub struct DataType {
    pub name: &'static str,
    decode: fn(&[u8]) -> Result<Value, String>,
    encode: fn(&(dyn Any + Send + Sync)) -> Result<Vec<u8>, String>,
    encode_to: fn(&(dyn Any + Send + Sync), &mut dyn Write) -> Result<(), String>,
}

impl DataType {
    pub fn of<T: Data>() -> DataType {
        DataType { name: T::TYPE, decode: decode_as::<T>, encode: encode_as::<T>, encode_to: encode_to_as::<T> }
    }

    /// Rebuilds a value from bytes produced by [`Value::encode`]. The caller has already
    /// checked the bytes against their hash; this only fails when the layout changed.
    pub fn decode(&self, bytes: &[u8]) -> Result<Value, String> {
        (self.decode)(bytes)
    }
}

impl fmt::Debug for DataType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)
    }
}

fn decode_as<T: Data>(bytes: &[u8]) -> Result<Value, String> {
    let data: T = postcard::from_bytes(bytes).map_err(|e| e.to_string())?;
    let hash = Hash::of_bytes(bytes);
    Ok(Value { inner: Arc::new(data), ty: DataType::of::<T>(), hash, encoded_len: bytes.len() })
}

fn encode_as<T: Data>(data: &(dyn Any + Send + Sync)) -> Result<Vec<u8>, String> {
    let data = data.downcast_ref::<T>().ok_or_else(|| format!("value is not a {}", T::TYPE))?;
    postcard::to_stdvec(data).map_err(|e| format!("cannot encode {}: {e}", T::TYPE))
}

fn encode_to_as<T: Data>(data: &(dyn Any + Send + Sync), out: &mut dyn Write) -> Result<(), String> {
    let data = data.downcast_ref::<T>().ok_or_else(|| format!("value is not a {}", T::TYPE))?;
    postcard::to_io(data, out).map(|_| ()).map_err(|e| format!("cannot encode {}: {e}", T::TYPE))
}

/// Where an encoding goes to be counted and hashed without being kept (buffered, so the hash
/// sees large blocks).
struct Digest {
    hasher: blake3::Hasher,
    len: usize,
}

impl Write for Digest {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.hasher.update(bytes);
        self.len += bytes.len();
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The identity and length of `data`'s encoding, computed as it streams by.
fn digest<T: Data>(data: &T) -> Result<(Hash, usize), String> {
    let mut sink = std::io::BufWriter::with_capacity(1 << 16, Digest { hasher: blake3::Hasher::new(), len: 0 });
    postcard::to_io(data, &mut sink).map_err(|e| format!("cannot encode {}: {e}", T::TYPE))?;
    let digest = sink.into_inner().map_err(|e| format!("cannot encode {}: {e}", T::TYPE))?;
    Ok((Hash::from_hasher(&digest.hasher), digest.len))
}

/// A type-erased, immutable, cheaply clonable node output.
#[derive(Clone)]
pub struct Value {
    inner: Arc<dyn Any + Send + Sync>,
    ty: DataType,
    hash: Hash,
    encoded_len: usize,
}

impl Value {
    /// Wraps `data`, encoding it once, as a stream that is hashed and counted and not kept, to
    /// compute its identity: a value never exists twice in memory. A disk cache encodes it again
    /// as it writes it ([`Value::encode_to`]).
    pub fn new<T: Data>(data: T) -> Result<Value, String> {
        let (hash, encoded_len) = digest(&data)?;
        Ok(Value { inner: Arc::new(data), ty: DataType::of::<T>(), hash, encoded_len })
    }

    pub fn type_name(&self) -> &'static str {
        self.ty.name
    }

    pub fn data_type(&self) -> DataType {
        self.ty
    }

    /// The content identity: equal for equal outputs, whoever produced them.
    pub fn hash(&self) -> Hash {
        self.hash
    }

    /// Size of the canonical encoding in bytes (what the caches count).
    pub fn encoded_len(&self) -> usize {
        self.encoded_len
    }

    pub fn get<T: Data>(&self) -> Option<&T> {
        self.inner.downcast_ref::<T>()
    }

    pub fn arc<T: Data>(&self) -> Option<Arc<T>> {
        self.inner.clone().downcast::<T>().ok()
    }

    /// The canonical encoding, computed again.
    pub fn encode(&self) -> Result<Vec<u8>, String> {
        (self.ty.encode)(self.inner.as_ref())
    }

    /// The canonical encoding, streamed into `out`.
    pub fn encode_to(&self, out: &mut dyn Write) -> Result<(), String> {
        (self.ty.encode_to)(self.inner.as_ref(), out)
    }
}

impl fmt::Debug for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Value<{}>({})", self.ty.name, self.hash.short())
    }
}
