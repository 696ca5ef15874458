;; Mailroom -- one domain, used by both the robot and the human.
;;
;; The robot takes a memo from the in-tray and carries it to a desk. On the
;; way it may, or may not, put a stamp on it. Two predicates describe the
;; building and are touched by no action at all (static atoms): whether the
;; east stairwell is closed for repairs, and whether the spare battery in the
;; charging cabinet is charged. The task never uses either of them.

(define (domain mailroom)
  (:requirements :strips :typing :negative-preconditions)

  (:types letter desk stairwell battery - object)

  (:predicates
    (in-tray ?l - letter)
    (carrying ?l - letter)
    (stamped ?l - letter)
    (delivered ?l - letter ?d - desk)
    (closed ?s - stairwell)      ; static: no action changes it
    (charged ?b - battery))      ; static: no action changes it

  (:action pick-up
    :parameters (?l - letter)
    :precondition (in-tray ?l)
    :effect (and (not (in-tray ?l)) (carrying ?l)))

  (:action stamp
    :parameters (?l - letter)
    :precondition (and (carrying ?l) (not (stamped ?l)))
    :effect (stamped ?l))

  (:action deliver
    :parameters (?l - letter ?d - desk)
    :precondition (carrying ?l)
    :effect (and (not (carrying ?l)) (delivered ?l ?d)))
)
