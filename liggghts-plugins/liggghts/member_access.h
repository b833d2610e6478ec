// SPDX-License-Identifier: GPL-3.0-or-later
// Legal access to a non-public member of a LIGGGHTS class (no rebuild, no
// `#define private public`): access checks do not apply to the template arguments of
// an explicit instantiation ([temp.explicit]), so
//
//   struct Tag { using type = T Class::*; friend type member_of(Tag); };
//   template struct XdemExpose<Tag, &Class::member>;
//
// (all at global scope, where the friend member_of(Tag) of both lives) leaves the member
// pointer in member_of(Tag{}), found by argument-dependent lookup.
// This changes nothing about the class layout (the ABI stays the Debian library's).
#ifndef XDEM_MEMBER_ACCESS_H
#define XDEM_MEMBER_ACCESS_H

template <class Tag, typename Tag::type Member>
struct XdemExpose {
  friend typename Tag::type member_of(Tag) { return Member; }
};

#endif
