"""The content seal of uavsec's files, recomputed from its definition (docs/formats.md, "Content
seal") with h5py and hashlib, independently of the C++ (src/uavsec/h5/seal.cc).

Every group of a file of format version 3 or later carries `content_sha256`, the SHA-256 of its
contents; `verify` raises SealError for a group whose contents no longer match (the file was
edited after uavsec wrote it) or that lacks its seal. A guard against edits, not a signature:
anyone can recompute it.
"""
import hashlib
import struct

import h5py
import numpy as np

SEAL_ATTRIBUTE = "content_sha256"
FIRST_SEALED_VERSION = 3
# The seal itself, and the dimension-scale bookkeeping (object references: file addresses).
UNSEALED_ATTRIBUTES = {SEAL_ATTRIBUTE, "DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"}
DOMAIN = b"uavsec content seal 1"
MAX_DEPTH = 16


class SealError(ValueError):
    """A group's contents do not match its seal, or a group that must be sealed is not."""


def _word(x):
    return struct.pack("<Q", x)


def _string(b):
    return _word(len(b)) + b


def _tag(type_id):
    cls = type_id.get_class()
    if cls == h5py.h5t.FLOAT:
        return "double"
    if cls == h5py.h5t.INTEGER:
        return "uint64" if type_id.get_sign() == h5py.h5t.SGN_NONE else "int64"
    if cls == h5py.h5t.STRING:
        return "string"
    return "other"


_NUMBER_DTYPES = {"double": "<f8", "int64": "<i8", "uint64": "<u8"}


def _without_padding(b):
    return b.rstrip(b"\0")


def _value(type_id, shape, read):
    """The canonical bytes of an attribute's or dataset's value. `read(array, memory_type)` fills
    `array`."""
    # uavsec writes fixed-length strings only; a variable-length one ends at its first NUL for
    # uavsec's reader, so it is sealed as `other` and matches no seal uavsec wrote.
    variable = type_id.get_class() == h5py.h5t.STRING and type_id.is_variable_str()
    tag = "other" if variable else _tag(type_id)
    shape = tuple(shape or ())
    count = int(np.prod(shape)) if shape else 1
    out = _string(tag.encode()) + _word(len(shape)) + b"".join(_word(d) for d in shape)
    if tag in _NUMBER_DTYPES:
        array = np.zeros(shape, dtype=_NUMBER_DTYPES[tag])
        if count > 0:
            read(array, None)
        return out + _word(count) + array.tobytes()
    if tag != "string":
        return out + _word(0)
    width = type_id.get_size()
    memory = type_id.copy()
    memory.set_strpad(h5py.h5t.STR_NULLPAD)
    array = np.zeros(shape, dtype=f"S{width}")
    if count > 0:
        read(array, memory)
    raw = array.tobytes()
    strings = [_without_padding(raw[i * width:(i + 1) * width]) for i in range(count)]
    return out + _word(len(strings)) + b"".join(_string(s) for s in strings)


def _attribute_value(obj, name):
    attr = h5py.h5a.open(obj.id, name.encode())
    return _value(attr.get_type(), attr.shape,
                  lambda array, memory: attr.read(array, mtype=memory))


def _dataset_value(dataset):
    dsid = dataset.id
    return _value(dsid.get_type(), dataset.shape,
                  lambda array, memory: dsid.read(h5py.h5s.ALL, h5py.h5s.ALL, array, mtype=memory))


def _attributes(obj):
    out = b""
    for name in sorted(obj.attrs.keys(), key=lambda n: n.encode()):
        if name in UNSEALED_ATTRIBUTES:
            continue
        out += b"A" + _string(name.encode()) + _attribute_value(obj, name)
    return out


def _scales(dataset):
    dsid = dataset.id
    out = _word(1 if h5py.h5ds.is_scale(dsid) else 0) + _word(dataset.ndim)
    for dim in range(dataset.ndim):
        names = []
        if h5py.h5ds.get_num_scales(dsid, dim) > 0:
            h5py.h5ds.iterate(dsid, dim, lambda scale: names.append(h5py.h5i.get_name(scale).rsplit(b"/", 1)[-1]))
        out += _word(len(names)) + b"".join(_string(n) for n in names)
    return out


def _sealed_version(group, inherited):
    if "format_version" not in group.attrs:
        return inherited
    version = group.attrs["format_version"]
    if np.asarray(version).dtype.kind not in "iu":
        return True
    return int(version) >= FIRST_SEALED_VERSION


def _walk(group, path, required, depth, on_group):
    if depth > MAX_DEPTH:
        raise SealError(f"group '{path}' is nested too deeply")
    required = _sealed_version(group, required)
    data = _string(DOMAIN) + _attributes(group)
    for name in sorted(group.keys(), key=lambda n: n.encode()):
        child = group[name]
        child_path = ("" if path == "/" else path + "/") + name
        if isinstance(child, h5py.Group):
            digest = _walk(child, child_path, required, depth + 1, on_group)
            data += b"G" + _string(name.encode()) + _string(digest.encode())
        else:
            data += (b"D" + _string(name.encode()) + _dataset_value(child) + _scales(child) +
                     _attributes(child) + b"E")
    digest = hashlib.sha256(data).hexdigest()
    on_group(group, path, required, digest)
    return digest


def content_digest(group):
    """The digest of `group`'s contents (64 hex digits), independent of where the group lies."""
    return _walk(group, "/", False, 0, lambda *args: None)


def stored_seal(group):
    """The group's `content_sha256` as str, or None."""
    if SEAL_ATTRIBUTE not in group.attrs:
        return None
    v = group.attrs[SEAL_ATTRIBUTE]
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


def verify(root, shown_as=None):
    """Raises SealError naming the file and the group unless every seal at and below `root`
    matches, and every group of format version >= 3 (its own or inherited) carries one."""
    shown = shown_as or root.file.filename

    def check(group, path, required, digest):
        stored = stored_seal(group)
        if stored is None:
            if required:
                raise SealError(f"'{shown}': group '{path}' has no {SEAL_ATTRIBUTE}, which every "
                                "group of a file of format version 3 or later carries: it was "
                                "changed after uavsec wrote it")
            return
        if stored != digest:
            raise SealError(f"'{shown}': group '{path}' was changed after uavsec wrote it (its "
                            f"{SEAL_ATTRIBUTE} does not match)")

    _walk(root, "/", False, 0, check)


def seal(root):
    """Writes the seal of `root` and of every group below it, children first (what uavsec's
    writers do last; for tests that edit a file and want its other checks to see the edit)."""
    def write(group, path, required, digest):
        if SEAL_ATTRIBUTE in group.attrs:
            del group.attrs[SEAL_ATTRIBUTE]
        memory = h5py.h5t.C_S1.copy()
        memory.set_size(len(digest))
        memory.set_strpad(h5py.h5t.STR_NULLPAD)
        memory.set_cset(h5py.h5t.CSET_UTF8)
        attr = h5py.h5a.create(group.id, SEAL_ATTRIBUTE.encode(), memory, h5py.h5s.create(h5py.h5s.SCALAR))
        attr.write(np.array(digest.encode(), dtype=f"S{len(digest)}"), mtype=memory)

    _walk(root, "/", False, 0, write)
