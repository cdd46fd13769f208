#!/usr/bin/python3
"""Writes phrasings.jsonl, the subtask generator's phrasing evaluation set (issue 20 point 2).

Each case is an instruction over one simulated scene (family, split, seed; the objects are in scenes.jsonl,
written by `build/bin/exs2d_subtask_phrasing_eval --dump_scene=FAMILY:SPLIT:SEED`) with what it means: the
expected subtasks (pick id, target id, text) and precedence edges (earlier pick, later pick), or the refusal
(status code and a word the message must name). The meaning is written here from the scene, by the rules a
person would read the instruction with, not by running the generator; where an instruction leaves a choice
open the generator's documented policy decides (scene order for "a block" or "two of the blocks", the first
free hole of a piece's shape, towers in scene order when all blocks are the same size).

    /usr/bin/python3 services/subtask_generator/eval/phrasings/make_phrasings.py

Categories: plain, synonyms, quantities, sequencing, relations, negation, filler, mismatches, nonsense.
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
HORIZONTAL = set("BCDEHIKOX")
VERTICAL = set("AHIMOTUVWXY")
HALF_TURN = set("HINOSXZ")
ALL_COLORS = ["blue", "red", "green", "orange", "yellow", "purple", "pink", "cyan", "brown", "gray", "white"]


def load_scenes():
    scenes = {}
    with open(os.path.join(HERE, "scenes.jsonl")) as f:
        for line in f:
            d = json.loads(line)
            scenes[(d["family"], d["split"], d["seed"])] = d["objects"]
    return scenes


class Scene:
    def __init__(self, family, split, seed, objects):
        self.family, self.split, self.seed, self.objects = family, split, seed, objects
        self.by_id = {o["id"]: o for o in objects}

    def of(self, category):
        return [o for o in self.objects if o["category"] == category]

    def colors_present(self):
        return {o["color"] for o in self.objects if o["color"]}

    def absent_color(self):
        for c in ["brown", "orange", "white", "purple", "cyan", "yellow", "pink", "gray"]:
            if c not in self.colors_present():
                return c
        raise ValueError("every colour present")

    # Words for objects, as the task families write subtask texts.
    def describe(self, o):
        c, label = o["color"], o["label"]
        if o["category"] == "letter":
            return f"{c} letter {label}"
        if o["category"] == "kit_piece":
            return f"{c} {label}"
        if o["category"] == "kit_hole":
            same = [h for h in self.of("kit_hole") if h["label"] == label]
            word = location_word(o, same)
            return f"{word + ' ' if word else ''}{label} hole"
        return f"{c} {o['category']}"

    def text(self, pick, target, stacking=False):
        prep = "on" if stacking or target["category"] in ("block", "kit_piece", "letter") else "in"
        return f"put the {self.describe(pick)} {prep} the {self.describe(target)}"


def location_word(o, group):
    """The families' rule for naming one of several same-shape holes ("left", "middle", "right")."""
    if len(group) < 2:
        return ""
    cx = sum(g["x"] for g in group) / len(group)
    cy = sum(g["y"] for g in group) / len(group)
    left = [g["y"] - cy for g in group]
    top = [g["x"] - cx for g in group]
    across = (max(left) - min(left)) >= (max(top) - min(top))
    key = (lambda g: g["y"] - cy) if across else (lambda g: g["x"] - cx)
    ordered = sorted(group, key=key)  # stable: scene order breaks ties
    words = ["right", "middle", "left"] if across else ["bottom", "middle", "top"]
    i = ordered.index(o)
    return words[0] if i == 0 else words[2] if i == len(ordered) - 1 else words[1]


def dist(a, b):
    return math.hypot(a["x"] - b["x"], a["y"] - b["y"])


CASES = []


def case(scene, category, instruction, subtasks=None, edges=(), refusal=None, names=None, gap=None):
    n = sum(1 for c in CASES if c["family"] == scene.family and c["category"] == category)
    entry = {"id": f"{scene.family}-{category}-{n + 1:02d}", "family": scene.family, "split": scene.split,
             "seed": scene.seed, "category": category, "instruction": instruction}
    if refusal:
        entry["refusal"] = {"code": refusal, "names": names}
    else:
        entry["subtasks"] = [{"pick": p["id"], "target": t["id"], "text": text} for p, t, text in subtasks]
        entry["edges"] = [[a["id"], b["id"]] for a, b in edges]
    if gap:
        entry["known_gap"] = gap
    CASES.append(entry)


def placements(scene, pairs, stacking=False):
    return [(p, t, scene.text(p, t, stacking)) for p, t in pairs]


def chain(scene, blocks, base):
    """A tower: first block on the base, each next one on the previous; edges along the chain."""
    pairs, below = [], base
    for b in blocks:
        pairs.append((b, below))
        below = b
    edges = [(blocks[i], blocks[i + 1]) for i in range(len(blocks) - 1)]
    return placements(scene, pairs, stacking=True), edges


def first_edges(first, others):
    return [(first, o) for o in others]


# ---------------------------------------------------------------------------------------------- (a) stack
def stack_cases(s):
    zone = s.of("zone")[0]
    zc = zone["color"]
    blocks = s.of("block")
    b = [x["color"] for x in blocks]
    x = s.absent_color()
    full = chain(s, blocks, zone)
    for text in [f"stack all the blocks on the {zc} zone", f"build a tower of all the blocks in the {zc} zone",
                 f"pile all the blocks up on the {zc} zone"]:
        case(s, "plain", text, *full)
    case(s, "plain", f"put the {b[0]} block in the {zc} zone", placements(s, [(blocks[0], zone)]))
    case(s, "plain", f"put the {b[1]} block on the {b[0]} block", placements(s, [(blocks[1], blocks[0])]))

    for text in [f"stack all the cubes on the {zc} square", f"pile the bricks onto the {zc} area",
                 f"stack every cube in the {zc} patch", f"build a tower of the blocks on the {zc} spot",
                 f"heap the cubes on the {zc} square zone"]:
        case(s, "synonyms", text, *full)

    case(s, "quantities", f"stack two blocks on the {zc} zone", *chain(s, blocks[:2], zone))
    case(s, "quantities", f"stack three of the blocks on the {zc} zone", *chain(s, blocks[:3], zone))
    case(s, "quantities", f"put a block in the {zc} zone", placements(s, [(blocks[0], zone)]))
    case(s, "quantities", f"stack all but one of the blocks on the {zc} zone", *chain(s, blocks[:-1], zone))
    case(s, "quantities", f"stack 2 cubes on the {zc} zone", *chain(s, blocks[:2], zone))
    case(s, "quantities", f"stack {['zero', 'one', 'two', 'three', 'four', 'five', 'six', 'seven'][len(blocks) + 1]} "
         f"blocks on the {zc} zone", refusal="FAILED_PRECONDITION", names=f"only {len(blocks)}")

    last = blocks[-1]
    case(s, "sequencing", f"stack all the blocks on the {zc} zone, starting with the {last['color']} one",
         *chain(s, [last] + blocks[:-1], zone))
    case(s, "sequencing", f"stack all the blocks on the {zc} zone, ending with the {b[0]} block",
         *chain(s, blocks[1:] + [blocks[0]], zone))
    two = placements(s, [(blocks[0], zone)]) + placements(s, [(blocks[1], blocks[0])], stacking=False)
    case(s, "sequencing", f"first put the {b[0]} block on the {zc} zone, then put the {b[1]} block on the {b[0]} block",
         two, [(blocks[0], blocks[1])])
    case(s, "sequencing", f"put the {b[1]} block on the {b[0]} block after putting the {b[0]} block in the {zc} zone",
         two, [(blocks[0], blocks[1])])
    three = two + placements(s, [(blocks[2], blocks[1])])
    case(s, "sequencing", f"put the {b[0]} block in the {zc} zone, then the {b[1]} block on the {b[0]} block, and "
         f"finally the {b[2]} block on the {b[1]} block", three, [(blocks[0], blocks[1]), (blocks[1], blocks[2])])

    nearest = min(blocks, key=lambda o: dist(o, zone))
    farthest = max(blocks, key=lambda o: dist(o, zone))
    case(s, "relations", f"put the block nearest to the {zc} zone in the {zc} zone", placements(s, [(nearest, zone)]))
    case(s, "relations", f"put the block farthest from the {zc} zone in the {zc} zone",
         placements(s, [(farthest, zone)]))
    ref = blocks[0]
    left = [o for o in blocks if o is not ref and o["y"] > ref["y"]]
    if left:
        pick = min(left, key=lambda o: dist(o, ref))
        case(s, "relations", f"put the block to the left of the {ref['color']} block in the {zc} zone",
             placements(s, [(pick, zone)]))
    else:
        case(s, "relations", f"put the block to the left of the {ref['color']} block in the {zc} zone",
             refusal="FAILED_PRECONDITION", names="left of")
    right = [o for o in blocks if o is not ref and o["y"] < ref["y"]]
    if right:
        pick = min(right, key=lambda o: dist(o, ref))
        case(s, "relations", f"put the block right of the {ref['color']} block on top of the {ref['color']} block",
             placements(s, [(pick, ref)]))

    case(s, "negation", f"stack all the blocks except the {b[0]} one on the {zc} zone", *chain(s, blocks[1:], zone))
    case(s, "negation", f"stack every block but the {b[1]} block on the {zc} zone",
         *chain(s, [o for o in blocks if o is not blocks[1]], zone))
    case(s, "negation", f"pile all blocks other than the {b[0]} and {b[1]} blocks on the {zc} zone",
         *chain(s, blocks[2:], zone))
    case(s, "negation", f"stack the blocks, but not the {b[-1]} one, on the {zc} zone", *chain(s, blocks[:-1], zone))

    for text in [f"please stack all the blocks on the {zc} zone", f"could you stack every block on the {zc} zone now",
                 f"robot, kindly pile all the blocks up on the {zc} zone, thanks",
                 f"I would like you to build a tower of all the blocks in the {zc} zone"]:
        case(s, "filler", text, *full)

    case(s, "mismatches", f"stack all the blocks on the {x} zone", refusal="FAILED_PRECONDITION", names=f"no {x} zone")
    case(s, "mismatches", f"put the {x} block on the {zc} zone", refusal="FAILED_PRECONDITION", names=f"no {x} block")
    case(s, "mismatches", f"stack the blocks in the {zc} bowl", refusal="FAILED_PRECONDITION", names=f"no {zc} bowl")
    case(s, "mismatches", f"put the letters in the {zc} zone", refusal="FAILED_PRECONDITION", names="letter")

    case(s, "nonsense", f"stack the wooden blocks on the {zc} zone", refusal="INVALID_ARGUMENT", names="wooden")
    case(s, "nonsense", "juggle the blocks", refusal="INVALID_ARGUMENT", names="juggle")
    case(s, "nonsense", f"stack all the blocks under the {zc} zone", refusal="INVALID_ARGUMENT", names="under")
    case(s, "nonsense", f"stack the blocks on the {zc} zone quickly and quietly", refusal="INVALID_ARGUMENT",
         names="quietly")

    # Written before they were first run.
    case(s, "synonyms", f"make a stack of the blocks on the {zc} zone", *full)
    case(s, "synonyms", f"put all blocks in a tower on the {zc} zone", *full)
    case(s, "sequencing", f"stack the blocks on the {zc} zone with the {b[-1]} block at the bottom",
         *chain(s, [blocks[-1]] + blocks[:-1], zone))
    case(s, "sequencing", f"stack the blocks on the {zc} zone, {b[-1]} first", *chain(s, [blocks[-1]] + blocks[:-1], zone))
    case(s, "sequencing", f"stack the blocks on the {zc} zone with the {b[0]} one on top",
         *chain(s, blocks[1:] + [blocks[0]], zone))
    case(s, "quantities", f"stack the {b[0]}, {b[1]} and {b[2]} blocks on the {zc} zone", *chain(s, blocks[:3], zone))
    case(s, "nonsense", f"put the {b[0]} block on the {zc} zone and stack the others on top of it",
         refusal="INVALID_ARGUMENT", names="others",
         gap=None)


# ---------------------------------------------------------------------------------------------- (b) bowls
def bowl_cases(s):
    bowls = {o["color"]: o for o in s.of("bowl")}
    blocks = s.of("block")
    matched = [o for o in blocks if o["color"] in bowls]
    pairs = [(o, bowls[o["color"]]) for o in matched]
    m = [o["color"] for o in matched]
    x = s.absent_color()
    other_bowl = next(c for c in bowls if c != m[0])
    full = placements(s, pairs)
    pair_of = {o["color"]: (o, bowls[o["color"]]) for o in matched}

    for text in ["put the blocks in the bowls with matching colors", "place each block in the bowl of the same color",
                 "put every block into the bowl that matches its color", "sort the blocks into the bowls by color"]:
        case(s, "plain", text, full)
    case(s, "plain", f"put the {m[0]} block in the {m[0]} bowl", placements(s, [pair_of[m[0]]]))
    case(s, "plain", f"put the {m[0]} block in the {other_bowl} bowl",
         placements(s, [(matched[0], bowls[other_bowl])]))
    case(s, "plain", "match every block to its bowl by color", full)

    for text in ["drop every cube into the container of the same colour", "sort the bricks into the dishes by colour",
                 "place each block in its matching basin", "put the cubes in the cups with matching colours"]:
        case(s, "synonyms", text, full)
    case(s, "synonyms", f"put the {m[1]} cube in the {m[1]} cup", placements(s, [pair_of[m[1]]]))

    case(s, "quantities", "put two of the blocks in bowls with the same color", placements(s, pairs[:2]))
    case(s, "quantities", "put one block in the bowl of the same colour", placements(s, pairs[:1]))
    case(s, "quantities", "put three blocks into the bowls that match their colours", placements(s, pairs[:3]))
    case(s, "quantities", "put all but one of the blocks in the bowls of the same colour", placements(s, pairs[:-1]))
    case(s, "quantities", "put a block in a bowl of the same colour", placements(s, pairs[:1]))
    case(s, "quantities", "put 2 blocks in the matching bowls", placements(s, pairs[:2]))

    first = matched[1]
    case(s, "sequencing", f"Place the blocks into the matching coloured bowls, starting with the {first['color']} one.",
         full, first_edges(first, [o for o in matched if o is not first]))
    case(s, "sequencing", f"first put the {m[0]} block in the {m[0]} bowl, then put the {m[1]} block in the {m[1]} bowl",
         placements(s, pairs[:2]), [(matched[0], matched[1])])
    case(s, "sequencing", f"put the {m[1]} block in the {m[1]} bowl after the {m[0]} block is in the {m[0]} bowl",
         placements(s, pairs[:2]), [(matched[0], matched[1])])
    case(s, "sequencing", f"put the {m[0]} block in the {m[0]} bowl, then the rest in the bowls of the same colour",
         full, first_edges(matched[0], matched[1:]))
    case(s, "sequencing", f"put the {m[0]} block in the {m[0]} bowl, then the {m[1]} one, and finally the {m[2]} one",
         placements(s, pairs[:3]), [(matched[0], matched[1]), (matched[1], matched[2])])
    case(s, "sequencing", f"before putting the {m[1]} block in the {m[1]} bowl, put the {m[0]} block in the {m[0]} bowl",
         placements(s, [pairs[1], pairs[0]]), [(matched[0], matched[1])])

    ref_bowl = bowls[m[0]]
    nearest = min(blocks, key=lambda o: dist(o, ref_bowl))
    if nearest["color"] in bowls:
        case(s, "relations", f"put the block closest to the {m[0]} bowl in the bowl of the same colour",
             placements(s, [(nearest, bowls[nearest["color"]])]))
    all_bowls = s.of("bowl")
    for block in matched[:2]:
        near_bowl = min(all_bowls, key=lambda o: dist(o, block))
        case(s, "relations", f"put the {block['color']} block in the bowl next to it",
             placements(s, [(block, near_bowl)]))
    far_bowl = max(all_bowls, key=lambda o: dist(o, matched[0]))
    case(s, "relations", f"put the {m[0]} block in the bowl farthest from it", placements(s, [(matched[0], far_bowl)]))
    ref = matched[0]
    left = [o for o in blocks if o is not ref and o["y"] > ref["y"]]
    if left:
        pick = min(left, key=lambda o: dist(o, ref))
        if pick["color"] in bowls:
            case(s, "relations", f"put the block left of the {ref['color']} block in the bowl of the same colour",
                 placements(s, [(pick, bowls[pick["color"]])]))
        else:
            case(s, "relations", f"put the block left of the {ref['color']} block in the bowl of the same colour",
                 refusal="FAILED_PRECONDITION", names="bowl")

    rest = [p for p in pairs if p[0] is not matched[0]]
    case(s, "negation", f"put the blocks in the bowls with matching colours except the {m[0]} one", placements(s, rest))
    case(s, "negation", f"put every block but the {m[0]} block in the bowl of its colour", placements(s, rest))
    case(s, "negation", f"place the blocks other than the {m[0]} block in their matching bowls", placements(s, rest))
    case(s, "negation", f"put all the blocks apart from the {m[0]} and the {m[1]} ones in the bowls of the same colour",
         placements(s, pairs[2:]))
    case(s, "negation", f"sort the blocks into the bowls by colour, but not the {m[0]} one", placements(s, rest))

    for text in ["please put the blocks in the bowls with matching colors",
                 "could you now sort the blocks into the bowls by colour, thanks",
                 "robot, I would like you to put every block into the bowl that matches its color"]:
        case(s, "filler", text, full)
    case(s, "filler", f"hey robot, go ahead and put the {m[0]} block in the {m[0]} bowl please",
         placements(s, [pair_of[m[0]]]))

    case(s, "mismatches", f"put the {x} block in the {x} bowl", refusal="FAILED_PRECONDITION", names=f"no {x} block")
    case(s, "mismatches", f"put the blocks in the {x} bowl", refusal="FAILED_PRECONDITION", names=f"no {x} bowl")
    case(s, "mismatches", f"stack all the blocks on the {m[0]} zone", refusal="FAILED_PRECONDITION",
         names=f"no {m[0]} zone")
    case(s, "mismatches", "put the letters in the bowls", refusal="FAILED_PRECONDITION", names="letter")

    case(s, "nonsense", "put the heavy blocks in the bowls of the same colour", refusal="INVALID_ARGUMENT",
         names="heavy")
    case(s, "nonsense", "make me a sandwich", refusal="INVALID_ARGUMENT", names="sandwich")
    case(s, "nonsense", f"throw the {m[0]} block at the {m[0]} bowl", refusal="INVALID_ARGUMENT", names="throw")
    case(s, "nonsense", f"put the {m[0]} block in the {m[0]} bowl twice", refusal="INVALID_ARGUMENT", names="twice")
    case(s, "nonsense", "don't put anything anywhere", refusal="INVALID_ARGUMENT", names="dont")

    # Written before they were first run (the README reports how the parser did on them then).
    case(s, "plain", "can you put each block into the bowl that has the same colour as it", full, gap=None)
    case(s, "plain", "put the blocks into their bowls", full)
    case(s, "synonyms", "match the blocks with the bowls by colour", full)
    case(s, "synonyms", "place the blocks in the corresponding bowls", full)
    case(s, "synonyms", "put each block in the same-coloured bowl", full)
    case(s, "quantities", "put the first two blocks in their bowls", placements(s, pairs[:2]))
    case(s, "quantities", f"put the {m[0]} and {m[1]} blocks in their bowls", placements(s, pairs[:2]))
    case(s, "quantities", f"put the {m[0]} block and the {m[1]} block in the bowls of the same colour",
         placements(s, pairs[:2]))
    case(s, "sequencing", "put the blocks in bowls of the same colour one at a time", full,
         [(matched[i], matched[i + 1]) for i in range(len(matched) - 1)])
    case(s, "sequencing", f"first the {m[0]} block into the {m[0]} bowl, then everything else into its matching bowl",
         full, first_edges(matched[0], matched[1:]))
    case(s, "sequencing", f"put the blocks in the bowls by colour, {m[1]} first", full,
         first_edges(matched[1], [o for o in matched if o is not matched[1]]))
    case(s, "nonsense", "put the pieces where they belong", refusal="INVALID_ARGUMENT", names="no place")


# ---------------------------------------------------------------------------------------------- (c) letters
def letter_cases(s):
    zone = s.of("zone")[0]
    zc = zone["color"]
    letters = s.of("letter")
    x = next(c for c in ["brown", "orange", "white", "purple", "cyan", "pink", "gray", "yellow"] if c != zc)
    sym = [o for o in letters if o["label"] in HORIZONTAL]
    non = [o for o in letters if o["label"] not in HORIZONTAL]
    vert = [o for o in letters if o["label"] in VERTICAL]
    half = [o for o in letters if o["label"] in HALF_TURN]
    to_zone = lambda objs: placements(s, [(o, zone) for o in objs])

    for text in [f"put the letters with a horizontal axis of symmetry in the {zc} zone",
                 f"move every letter that is symmetric about a horizontal axis into the {zc} zone",
                 f"place the letters whose top and bottom halves mirror each other in the {zc} zone",
                 f"find the letters with a horizontal line of symmetry and put them in the {zc} zone"]:
        case(s, "plain", text, to_zone(sym))
    case(s, "plain", f"put the {letters[0]['color']} letter {letters[0]['label']} in the {zc} zone",
         to_zone([letters[0]]))
    case(s, "plain", f"put the letter {letters[1]['label']} in the {zc} zone", to_zone([letters[1]]))
    if half:
        case(s, "plain", f"move the letters that look the same upside down into the {zc} zone", to_zone(half))
    else:
        case(s, "plain", f"move the letters that look the same upside down into the {zc} zone",
             refusal="FAILED_PRECONDITION", names="look the same upside down")

    for text in [f"move the characters with a horizontal axis of symmetry into the {zc} area",
                 f"place the letters that are symmetric top to bottom on the {zc} square",
                 f"put the letters whose top and bottom halves mirror each other in the {zc} patch"]:
        case(s, "synonyms", text, to_zone(sym))
    case(s, "synonyms", f"put the letters with a vertical axis of symmetry in the {zc} zone",
         to_zone(vert) if vert else None, refusal=None if vert else "FAILED_PRECONDITION",
         names=None if vert else "vertical")
    case(s, "synonyms", f"put the {letters[0]['color']} glyph {letters[0]['label']} in the {zc} region",
         to_zone([letters[0]]))

    if len(sym) >= 2:
        case(s, "quantities", f"put two of the letters with a horizontal axis of symmetry in the {zc} zone",
             to_zone(sym[:2]))
    else:
        case(s, "quantities", f"put two of the letters with a horizontal axis of symmetry in the {zc} zone",
             refusal="FAILED_PRECONDITION", names="only 1")
    case(s, "quantities", f"put one letter with a horizontal line of symmetry in the {zc} zone", to_zone(sym[:1]))
    case(s, "quantities", f"put three letters in the {zc} zone", to_zone(letters[:3]))
    case(s, "quantities", f"put a letter in the {zc} zone", to_zone(letters[:1]))
    case(s, "quantities", f"put all but one of the letters in the {zc} zone", to_zone(letters[:-1]))

    if len(sym) >= 2:
        first = sym[-1]
        case(s, "sequencing", f"put the letters with a horizontal axis of symmetry in the {zc} zone, starting with the "
             f"{first['label']}", to_zone(sym), first_edges(first, [o for o in sym if o is not first]))
    l0, l1 = letters[0], letters[1]
    case(s, "sequencing", f"first put the letter {l0['label']} in the {zc} zone, then the letter {l1['label']}",
         to_zone([l0, l1]), [(l0, l1)])
    case(s, "sequencing", f"put the letter {l1['label']} in the {zc} zone after the letter {l0['label']}",
         to_zone([l0, l1]), [(l0, l1)])
    case(s, "sequencing", f"put the letter {l0['label']} in the {zc} zone and then put the letter {l1['label']} in the "
         f"{zc} zone", to_zone([l0, l1]), [(l0, l1)])

    nearest = min(letters, key=lambda o: dist(o, zone))
    farthest = max(letters, key=lambda o: dist(o, zone))
    case(s, "relations", f"put the letter nearest to the {zc} zone in the {zc} zone", to_zone([nearest]))
    case(s, "relations", f"put the letter farthest from the {zc} zone into the {zc} zone", to_zone([farthest]))
    ref = letters[0]
    left = [o for o in letters if o is not ref and o["y"] > ref["y"]]
    if left:
        case(s, "relations", f"put the letter left of the letter {ref['label']} in the {zc} zone",
             to_zone([min(left, key=lambda o: dist(o, ref))]))
    else:
        case(s, "relations", f"put the letter left of the letter {ref['label']} in the {zc} zone",
             refusal="FAILED_PRECONDITION", names="left of")

    case(s, "negation", f"put the letters without a horizontal axis of symmetry in the {zc} zone", to_zone(non))
    case(s, "negation", f"put all the letters except the {letters[0]['label']} in the {zc} zone", to_zone(letters[1:]))
    case(s, "negation", f"put every letter but the {letters[1]['color']} one in the {zc} zone",
         to_zone([o for o in letters if o is not letters[1]]))
    if len(sym) >= 2:
        case(s, "negation", f"put the letters with a horizontal axis of symmetry, except the letter {sym[0]['label']}, "
             f"in the {zc} zone", to_zone(sym[1:]))

    for text in [f"please put the letters with a horizontal axis of symmetry in the {zc} zone",
                 f"hey robot, could you move every letter that is symmetric about a horizontal axis into the {zc} zone now",
                 f"I want you to find the letters with a horizontal line of symmetry and put them in the {zc} zone"]:
        case(s, "filler", text, to_zone(sym))

    case(s, "mismatches", f"put the letters with a horizontal axis of symmetry in the {x} zone",
         refusal="FAILED_PRECONDITION", names=f"no {x} zone")
    case(s, "mismatches", f"put the letter Q in the {zc} zone", refusal="FAILED_PRECONDITION", names="Q")
    case(s, "mismatches", f"put the letters in the {zc} bowl", refusal="FAILED_PRECONDITION", names=f"no {zc} bowl")

    case(s, "nonsense", f"put the letters with a horizontal axis of symmetry in the {zc} zone in alphabetical order",
         refusal="INVALID_ARGUMENT", names="alphabetical")
    case(s, "nonsense", f"put the symmetric letters in the {zc} zone", refusal="INVALID_ARGUMENT", names="axis")
    case(s, "nonsense", f"put the prettiest letters in the {zc} zone", refusal="INVALID_ARGUMENT", names="prettiest")
    case(s, "nonsense", "sing the alphabet", refusal="INVALID_ARGUMENT", names="sing")

    # Written before they were first run.
    case(s, "synonyms", f"put all the letters that have horizontal symmetry in the {zc} zone", to_zone(sym))
    case(s, "synonyms", f"move the horizontally symmetric letters to the {zc} zone", to_zone(sym))
    case(s, "synonyms", f"put every letter with a horizontal mirror line in the {zc} zone", to_zone(sym))
    case(s, "negation", f"put the letters that are not symmetric about a horizontal axis in the {zc} zone", to_zone(non))
    case(s, "quantities", f"put the {letters[0]['label']} and the {letters[1]['label']} in the {zc} zone",
         to_zone(letters[:2]))


# ---------------------------------------------------------------------------------------------- (d) kit
def kit_assignment(s, pieces):
    """Each piece to the first free hole of its shape, in scene order."""
    used, pairs = set(), []
    for p in pieces:
        hole = next(h for h in s.of("kit_hole") if h["label"] == p["label"] and h["id"] not in used)
        used.add(hole["id"])
        pairs.append((p, hole))
    return pairs


def kit_cases(s):
    pieces = s.of("kit_piece")
    kit = s.of("kit")[0]
    x = s.absent_color()
    full_pairs = kit_assignment(s, pieces)
    full = placements(s, full_pairs)
    shapes = [p["label"] for p in pieces]
    unique = [p for p in pieces if shapes.count(p["label"]) == 1]
    dup = [p for p in pieces if shapes.count(p["label"]) > 1]
    name = lambda p: f"{p['color']} {p['label']}"

    for text in ["assemble the kit", "put all the shapes inside the holes they fit in",
                 "put each piece into the kit hole of the same shape", "fit all the pieces into their holes in the kit"]:
        case(s, "plain", text, full)
    for p in unique[:2]:
        hole = next(h for h in s.of("kit_hole") if h["label"] == p["label"])
        case(s, "plain", f"put the {name(p)} in the {p['label']} hole", placements(s, [(p, hole)]))
    if dup:
        p = dup[0]
        holes = [h for h in s.of("kit_hole") if h["label"] == p["label"]]
        hole = holes[-1]
        word = location_word(hole, holes)
        case(s, "plain", f"put the {name(p)} in the {word} {p['label']} hole", placements(s, [(p, hole)]))

    for text in ["put every piece in its slot", "complete the kit", "fill the kit with the pieces",
                 "put each shape into its matching cavity"]:
        case(s, "synonyms", text, full)
    if unique:
        p = unique[0]
        hole = next(h for h in s.of("kit_hole") if h["label"] == p["label"])
        case(s, "synonyms", f"put the {name(p)} into the {p['label']} slot", placements(s, [(p, hole)]))

    case(s, "quantities", "put two pieces in their holes", placements(s, full_pairs[:2]))
    case(s, "quantities", "put one piece into its hole", placements(s, full_pairs[:1]))
    case(s, "quantities", "put three of the shapes in the holes they fit in", placements(s, full_pairs[:3]))
    case(s, "quantities", "put all but one of the pieces into their holes", placements(s, full_pairs[:-1]))

    first = pieces[2]
    case(s, "sequencing", f"assemble the kit, starting with the {name(first)}", full,
         first_edges(first, [p for p in pieces if p is not first]))
    p0, p1 = pieces[0], pieces[1]
    case(s, "sequencing", f"put the {name(p0)} in its hole first, then the {name(p1)}",
         placements(s, kit_assignment(s, [p0, p1])), [(p0, p1)])
    if unique:
        u = unique[0]
        case(s, "sequencing", f"first put the {name(u)} into the {u['label']} hole, then assemble the rest of the kit",
             full, first_edges(u, [p for p in pieces if p is not u]))
    case(s, "sequencing", f"put the {name(p1)} in its hole after the {name(p0)}",
         placements(s, kit_assignment(s, [p0, p1])), [(p0, p1)])

    nearest = min(pieces, key=lambda o: dist(o, kit))
    farthest = max(pieces, key=lambda o: dist(o, kit))
    # One piece alone takes the first hole of its shape.
    case(s, "relations", "put the piece nearest to the kit into its hole", placements(s, kit_assignment(s, [nearest])))
    case(s, "relations", "put the piece farthest from the kit in its hole",
         placements(s, kit_assignment(s, [farthest])))
    if dup:
        p = dup[0]
        holes = [h for h in s.of("kit_hole") if h["label"] == p["label"]]
        near = min(holes, key=lambda h: dist(h, p))
        case(s, "relations", f"put the {name(p)} in the {p['label']} hole nearest to it", placements(s, [(p, near)]))

    others = [(p, h) for p, h in full_pairs if p is not pieces[0]]
    case(s, "negation", f"assemble the kit except the {name(pieces[0])}",
         placements(s, kit_assignment(s, pieces[1:])))
    case(s, "negation", f"put every piece but the {pieces[1]['color']} one into its hole",
         placements(s, kit_assignment(s, [p for p in pieces if p is not pieces[1]])))
    case(s, "negation", f"put all the pieces except the {name(pieces[0])} in their holes",
         placements(s, kit_assignment(s, pieces[1:])))
    del others

    for text in ["please assemble the kit", "could you put all the shapes inside the holes they fit in, thanks",
                 "robot, now put each piece into the kit hole of the same shape"]:
        case(s, "filler", text, full)

    case(s, "mismatches", f"put the {x} {shapes[0]} in the {shapes[0]} hole", refusal="FAILED_PRECONDITION",
         names=f"no {x} {shapes[0]}")
    star = next(sh for sh in ["star", "heart", "hexagon", "diamond"] if sh not in shapes)
    case(s, "mismatches", f"put the {pieces[0]['color']} {star} in the {star} hole", refusal="FAILED_PRECONDITION",
         names=star)
    case(s, "mismatches", "put the pieces in the bowls", refusal="FAILED_PRECONDITION", names="bowl")

    case(s, "nonsense", "assemble the kit backwards", refusal="INVALID_ARGUMENT", names="backwards")
    case(s, "nonsense", "paint the kit red", refusal="INVALID_ARGUMENT", names="paint")
    case(s, "nonsense", "put the pieces in their holes and then dance", refusal="INVALID_ARGUMENT", names="dance")

    # Written before they were first run.
    case(s, "synonyms", "put the pieces into the kit", full)
    case(s, "synonyms", "put each shape in the matching hole", full)
    case(s, "synonyms", "place every piece in the hole with the same shape", full)
    if dup:
        sh = dup[0]["label"]
        same = [p for p in pieces if p["label"] == sh]
        case(s, "quantities", f"put the {sh} pieces in the {sh} holes", placements(s, kit_assignment(s, same)))


def main():
    scenes = load_scenes()
    makers = {"stack-blocks-in-zone": stack_cases, "blocks-in-bowls": bowl_cases,
              "symmetric-letters": letter_cases, "assemble-kit": kit_cases}
    for (family, split, seed), objects in sorted(scenes.items(), key=lambda kv: (list(makers).index(kv[0][0]),
                                                                                   kv[0][1], kv[0][2])):
        # Two scenes per family and split: seeds 1 and 2 (seed 3 is dumped for the brown-zone letters scene).
        if seed > 2 and not (family == "symmetric-letters" and split == "train"):
            continue
        makers[family](Scene(family, split, seed, objects))
    with open(os.path.join(HERE, "phrasings.jsonl"), "w") as f:
        f.write("# Generated by make_phrasings.py from scenes.jsonl; edit the script, not this file.\n")
        for entry in CASES:
            f.write(json.dumps(entry) + "\n")
    counts = {}
    for c in CASES:
        counts[c["category"]] = counts.get(c["category"], 0) + 1
    print(len(CASES), "cases", counts)


if __name__ == "__main__":
    main()
