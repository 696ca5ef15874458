;; Stockroom -- one domain, used by both the robot and the human.
;;
;; A box of toner sits behind the locked stockroom door. With a keycard the
;; robot can unlock the door; once it is unlocked the robot fetches the box
;; and delivers it. Whether the lights are on matters to no action.

(define (domain stockroom)
  (:requirements :strips :typing :negative-preconditions)

  (:types door item - object)

  (:predicates
    (has-keycard)                 ; the robot carries a keycard
    (lights-on)                   ; static: the corridor lights are on
    (locked ?d - door)
    (behind ?i - item ?d - door)  ; the item is stored behind the door
    (delivered ?i - item))

  (:action unlock
    :parameters (?d - door)
    :precondition (and (has-keycard) (locked ?d))
    :effect (not (locked ?d)))

  (:action fetch
    :parameters (?i - item ?d - door)
    :precondition (and (behind ?i ?d) (not (locked ?d)))
    :effect (and (not (behind ?i ?d)) (delivered ?i)))
)
