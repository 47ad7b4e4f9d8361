//! The binary buffer of a glTF being written, with its bufferViews and accessors
//! (glTF 2.0 §3.6): every view starts on a 4-byte boundary (or keeps the source view's
//! offset modulo 4, so the accessors inside it stay aligned).

pub(crate) const ARRAY_BUFFER: u32 = 34962;
pub(crate) const ELEMENT_ARRAY_BUFFER: u32 = 34963;

type Json = serde_json::Value;

#[derive(Default)]
pub(crate) struct Bin {
    pub data: Vec<u8>,
    pub views: Vec<Json>,
    pub accessors: Vec<Json>,
}

impl Bin {
    /// A new bufferView of buffer 0 holding `bytes`; its index.
    pub fn view(&mut self, bytes: &[u8], target: Option<u32>, stride: Option<usize>) -> usize {
        self.pad_to(0);
        let mut v =
            serde_json::json!({ "buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            v["target"] = t.into();
        }
        if let Some(s) = stride {
            v["byteStride"] = s.into();
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// A copy of a source bufferView (its JSON `source`, its bytes `bytes`), placed at the
    /// source's offset modulo 4; its index.
    pub fn copy_view(&mut self, source: &Json, bytes: &[u8]) -> usize {
        let old = source.get("byteOffset").and_then(Json::as_u64).unwrap_or(0) as usize;
        self.pad_to(old % 4);
        let mut v = source.clone();
        if let Some(o) = v.as_object_mut() {
            o.insert("buffer".into(), 0.into());
            o.insert("byteOffset".into(), self.data.len().into());
            o.insert("byteLength".into(), bytes.len().into());
            if let Some(e) = o.get_mut("extensions").and_then(Json::as_object_mut) {
                e.remove(crate::gltf_source::MESHOPT);
                e.remove("KHR_meshopt_compression");
            }
            if o.get("extensions").and_then(Json::as_object).is_some_and(|e| e.is_empty()) {
                o.remove("extensions");
            }
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    pub fn accessor(&mut self, a: Json) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Zero bytes up to the next offset that is `rem` modulo 4.
    fn pad_to(&mut self, rem: usize) {
        while self.data.len() % 4 != rem {
            self.data.push(0);
        }
    }
}
