;!knitout-2
;;Machine: SWGN2
;;Gauge: 15
;;Carriers: 1 2 3 4 5 6 7 8 9 10
;;Position: Center
; two 4x4 cables on a 22-needle jersey swatch, written for knitsim's tests: on f3..f10 the
; left group crosses over the right (its transfers come first), on f13..f20 the right group over the left
inhook 3
tuck - f22 3
tuck - f20 3
tuck - f18 3
tuck - f16 3
tuck - f14 3
tuck - f12 3
tuck - f10 3
tuck - f8 3
tuck - f6 3
tuck - f4 3
tuck - f2 3
tuck + f1 3
tuck + f3 3
tuck + f5 3
tuck + f7 3
tuck + f9 3
tuck + f11 3
tuck + f13 3
tuck + f15 3
tuck + f17 3
tuck + f19 3
tuck + f21 3
releasehook 3
; course 0
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; course 1
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; course 2
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; two 4x4 cables: on f3..f10 the left group crosses in front (sent first),
; on f13..f20 the right group does
xfer f3 b3
xfer f4 b4
xfer f5 b5
xfer f6 b6
xfer f7 b7
xfer f8 b8
xfer f9 b9
xfer f10 b10
rack 4
xfer b3 f7
xfer b4 f8
xfer b5 f9
xfer b6 f10
rack 0
rack -4
xfer b7 f3
xfer b8 f4
xfer b9 f5
xfer b10 f6
rack 0
xfer f13 b13
xfer f14 b14
xfer f15 b15
xfer f16 b16
xfer f17 b17
xfer f18 b18
xfer f19 b19
xfer f20 b20
rack -4
xfer b17 f13
xfer b18 f14
xfer b19 f15
xfer b20 f16
rack 0
rack 4
xfer b13 f17
xfer b14 f18
xfer b15 f19
xfer b16 f20
rack 0
; course 3
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; course 4
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; course 5
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; course 6
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; course 7
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; course 8
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; two 4x4 cables: on f3..f10 the left group crosses in front (sent first),
; on f13..f20 the right group does
xfer f3 b3
xfer f4 b4
xfer f5 b5
xfer f6 b6
xfer f7 b7
xfer f8 b8
xfer f9 b9
xfer f10 b10
rack 4
xfer b3 f7
xfer b4 f8
xfer b5 f9
xfer b6 f10
rack 0
rack -4
xfer b7 f3
xfer b8 f4
xfer b9 f5
xfer b10 f6
rack 0
xfer f13 b13
xfer f14 b14
xfer f15 b15
xfer f16 b16
xfer f17 b17
xfer f18 b18
xfer f19 b19
xfer f20 b20
rack -4
xfer b17 f13
xfer b18 f14
xfer b19 f15
xfer b20 f16
rack 0
rack 4
xfer b13 f17
xfer b14 f18
xfer b15 f19
xfer b16 f20
rack 0
; course 9
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; course 10
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; course 11
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; course 12
knit - f22 3
knit - f21 3
knit - f20 3
knit - f19 3
knit - f18 3
knit - f17 3
knit - f16 3
knit - f15 3
knit - f14 3
knit - f13 3
knit - f12 3
knit - f11 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
; course 13
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit + f11 3
knit + f12 3
knit + f13 3
knit + f14 3
knit + f15 3
knit + f16 3
knit + f17 3
knit + f18 3
knit + f19 3
knit + f20 3
knit + f21 3
knit + f22 3
; bind-off
xfer f22 b22
rack -1
xfer b22 f21
rack 0
knit - f21 3
xfer f21 b21
rack -1
xfer b21 f20
rack 0
knit - f20 3
xfer f20 b20
rack -1
xfer b20 f19
rack 0
knit - f19 3
xfer f19 b19
rack -1
xfer b19 f18
rack 0
knit - f18 3
xfer f18 b18
rack -1
xfer b18 f17
rack 0
knit - f17 3
xfer f17 b17
rack -1
xfer b17 f16
rack 0
knit - f16 3
xfer f16 b16
rack -1
xfer b16 f15
rack 0
knit - f15 3
xfer f15 b15
rack -1
xfer b15 f14
rack 0
knit - f14 3
xfer f14 b14
rack -1
xfer b14 f13
rack 0
knit - f13 3
xfer f13 b13
rack -1
xfer b13 f12
rack 0
knit - f12 3
xfer f12 b12
rack -1
xfer b12 f11
rack 0
knit - f11 3
xfer f11 b11
rack -1
xfer b11 f10
rack 0
knit - f10 3
xfer f10 b10
rack -1
xfer b10 f9
rack 0
knit - f9 3
xfer f9 b9
rack -1
xfer b9 f8
rack 0
knit - f8 3
xfer f8 b8
rack -1
xfer b8 f7
rack 0
knit - f7 3
xfer f7 b7
rack -1
xfer b7 f6
rack 0
knit - f6 3
xfer f6 b6
rack -1
xfer b6 f5
rack 0
knit - f5 3
xfer f5 b5
rack -1
xfer b5 f4
rack 0
knit - f4 3
xfer f4 b4
rack -1
xfer b4 f3
rack 0
knit - f3 3
xfer f3 b3
rack -1
xfer b3 f2
rack 0
knit - f2 3
xfer f2 b2
rack -1
xfer b2 f1
rack 0
knit - f1 3
outhook 3
drop f1
